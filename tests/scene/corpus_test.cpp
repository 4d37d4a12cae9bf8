// The broken-input corpus (tests/corpus, see its README): every file is refused with ErrorCode::bad_input
// and one line that names the file and the problem; the misnamed-but-valid files load with a warning.
#include "kiln/scene/load.h"
#include "test_util.h"

namespace kiln::scene {
namespace {

struct Broken {
  const char* file;
  const char* problem;  // a fragment the message must contain
};

const Broken kBroken[] = {
    {"truncated.glb", "GLB"},
    {"bad_json.gltf", "parse error"},
    {"missing_buffer.gltf", "does_not_exist.bin' not found"},
    {"index_out_of_range.gltf", "index 7"},
    {"accessor_overflow.gltf", "needs 1200 bytes but buffer view 0 holds 48"},
    {"bufferview_overflow.gltf", "buffer view 0"},
    {"nan_positions.gltf", "not finite"},
    {"inf_positions.gltf", "not finite"},
    {"no_triangles.gltf", "no triangles"},
    {"no_meshes.gltf", "no triangles"},
    {"bad_image.gltf", "cannot decode"},
    {"bad_image_external.gltf", "bad_image_external.png"},
    {"empty.glb", "empty"},
    {"empty.gltf", "empty"},
    {"wrong_extension.fbx", "unsupported file extension '.fbx'"},
    {"node_cycle.gltf", "cycle"},
    {"bad_accessor_type.gltf", "expected VEC3"},
    {"negative_index.gltf", "material 99"},
    {"obj_bad.obj", "vertex 99"},
    {"obj_nan.obj", "not finite"},
};

void PrintTo(const Broken& b, std::ostream* os) { *os << b.file; }

class Corpus : public ::testing::TestWithParam<Broken> {};

TEST_P(Corpus, RefusedWithOneLineNamingFileAndProblem) {
  const auto path = test::source_dir() / "tests/corpus" / GetParam().file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  auto scene = load_scene(path);
  ASSERT_FALSE(scene.ok()) << GetParam().file << " loaded";
  const Error& e = scene.error();
  EXPECT_EQ(e.code, ErrorCode::bad_input);
  EXPECT_EQ(e.message.rfind(path.string() + ": ", 0), 0u) << e.message;
  EXPECT_EQ(e.message.find('\n'), std::string::npos) << e.message;
  EXPECT_NE(e.message.find(GetParam().problem), std::string::npos) << e.message;
}

INSTANTIATE_TEST_SUITE_P(Files, Corpus, ::testing::ValuesIn(kBroken),
                         [](const auto& test_info) { return test::param_name(test_info.param.file); });

TEST(Corpus, DirectoryInsteadOfAFile) {
  test::TempDir dir;
  auto fake = dir.path() / "scene.gltf";
  std::filesystem::create_directory(fake);
  auto scene = load_scene(fake);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().code, ErrorCode::bad_input);
  EXPECT_NE(scene.error().message.find("is a directory"), std::string::npos) << scene.error().message;
}

TEST(Corpus, MissingFile) {
  auto scene = load_scene(test::source_dir() / "tests/corpus/no_such_file.glb");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().code, ErrorCode::bad_input);
  EXPECT_NE(scene.error().message.find("no such file"), std::string::npos);
}

bool has_warning(const Scene& s, const std::string& code) {
  for (const auto& w : s.warnings)
    if (w.code == code) return true;
  return false;
}

TEST(Corpus, MisnamedFilesAreSniffedAndLoadWithAWarning) {
  for (const char* f : {"gltf_named_glb.glb", "glb_named_gltf.gltf"}) {
    auto scene = load_scene(test::source_dir() / "tests/corpus" / f);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_TRUE(has_warning(*scene, "wrong_extension")) << f;
    EXPECT_EQ(scene->triangle_count(), 2u);
  }
}

TEST(Corpus, ObjWithMissingMaterialLibraryLoadsWithAWarning) {
  auto scene = load_scene(test::source_dir() / "tests/corpus/obj_missing_mtl.obj");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_TRUE(has_warning(*scene, "obj_warning"));
  EXPECT_GT(scene->triangle_count(), 0u);
}

}  // namespace
}  // namespace kiln::scene
