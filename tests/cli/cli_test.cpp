// The `kiln` executable: help, exit codes, the one-line error contract, `kiln info` text and JSON.
#include <algorithm>
#include <cstring>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace kiln {
namespace {

using test::run_kiln;

std::string q(const std::filesystem::path& p) {
  std::string quoted(1, '\'');  // (not "'" + … + "'": GCC 12 warns of a memcpy overlap that is not there)
  quoted += p.string();
  quoted += '\'';
  return quoted;
}

TEST(Cli, HelpOnEveryCommand) {
  auto top = run_kiln("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("info"), std::string::npos);
  auto info = run_kiln("info --help");
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.out.find("--json"), std::string::npos);
  EXPECT_NE(info.out.find("--quiet"), std::string::npos);
}

TEST(Cli, BadCommandLineIsExitCode2WithOneLine) {
  for (const char* args : {"", "frobnicate", "info", "info a.gltf b.gltf", "info --no-such-flag x.gltf"}) {
    auto r = run_kiln(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("kiln: error: ", 0), 0u) << r.err;
  }
}

TEST(Cli, InfoOnTheExampleCornellBox) {
  auto r = run_kiln("info " + q(test::source_dir() / "examples/cornell-box/cornell-box.gltf"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("triangles   32"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("emissive    2 triangles"), std::string::npos) << r.out;
}

TEST(Cli, InfoJson) {
  auto r = run_kiln("info --json -q " + q(test::source_dir() / "tests/data/accessors/features.gltf"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["totals"]["lights"], 3);
  EXPECT_EQ(j["lights"][1]["type"], "spot");
  EXPECT_EQ(j["totals"]["emissive_triangles"], 2);
  EXPECT_NEAR(j["totals"]["emitted_power"][0].get<double>(), M_PI * 5.0 * 1.0, 1e-4);  // π L A, A = 1 m²
  EXPECT_EQ(j["totals"]["lightmapped_instances"].get<int>(), j["totals"]["instances"].get<int>() - 1);
  EXPECT_TRUE(j["bounds"]["min"].is_array());
  EXPECT_TRUE(j["warnings"].is_array());
}

std::vector<std::string> broken_corpus() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(test::source_dir() / "tests/corpus")) {
    const std::string name = e.path().filename().string();
    if (name == "README.md" || name == "make_corpus.py" || name == "bad_image_external.png") continue;
    if (name == "gltf_named_glb.glb" || name == "glb_named_gltf.gltf" || name == "obj_missing_mtl.obj") continue;
    files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  return files;
}

class CliCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(CliCorpus, ExitCode3AndOneLine) {
  const auto path = test::source_dir() / "tests/corpus" / GetParam();
  auto r = run_kiln("info -q " + q(path));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("kiln: error: " + path.string() + ": ", 0), 0u) << r.err;
  EXPECT_TRUE(r.out.empty()) << "printed a report: " << r.out;
}

INSTANTIATE_TEST_SUITE_P(Files, CliCorpus, ::testing::ValuesIn(broken_corpus()),
                         [](const auto& test_info) { return test::param_name(test_info.param); });

TEST(Cli, CorpusIsComplete) { EXPECT_GE(broken_corpus().size(), 20u); }

TEST(Cli, DirectoryInsteadOfAFile) {
  test::TempDir dir;
  std::filesystem::create_directory(dir.path() / "dir.glb");
  auto r = run_kiln("info " + q(dir.path() / "dir.glb"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos);
}

TEST(Cli, InfoSucceedsOnEverySharedScene) {
  KILN_REQUIRE_SHARED_SCENES();
  int checked = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::shared_scenes())) {
    std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb" && ext != ".obj") continue;
    auto r = run_kiln("info -q " + q(e.path()));
    EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
    EXPECT_NE(r.out.find("triangles"), std::string::npos);
    ++checked;
  }
  EXPECT_GE(checked, 11);
}

TEST(Cli, NvproWarningsAreReported) {
  KILN_REQUIRE_SHARED_SCENES();
  auto r = run_kiln("info -q " + q(test::shared_scenes() / "cornell-box-nvpro/cornellBox.gltf"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("kiln: warning: "), std::string::npos);
  EXPECT_NE(r.err.find("image 0, which does not exist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("emissiveFactor (10, 10, 10)"), std::string::npos) << r.err;
}

// The JSON chunk of a .glb.
nlohmann::json glb_json(const std::filesystem::path& p) {
  std::string bytes = test::read_text(p);
  EXPECT_GE(bytes.size(), 20u);
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return nlohmann::json::parse(bytes.substr(20, length));
}

TEST(CliAtlas, WritesSceneReportAndPicture) {
  test::TempDir dir;
  auto out = dir.path() / "box.glb", report = dir.path() / "atlas.json", png = dir.path() / "atlas.png";
  auto r = run_kiln("atlas " + q(test::source_dir() / "examples/cornell-box/cornell-box.gltf") + " -o " + q(out) +
                    " --resolution 256 --packer horizon --report " + q(report) + " --debug-image " + q(png));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(report));
  EXPECT_EQ(j["pages"], 1);
  EXPECT_EQ(j["width"], 256);
  EXPECT_EQ(j["packer"], "horizon");
  EXPECT_EQ(j["overlaps"], 0);
  EXPECT_EQ(j["padding_violations"], 0);
  EXPECT_GT(j["utilization"].get<double>(), 0.3);
  EXPECT_EQ(j["charts"].get<int>(), j["planar_charts"].get<int>());  // the box is all planar
  EXPECT_TRUE(std::filesystem::file_size(png) > 100);
  auto doc = glb_json(out);
  EXPECT_EQ(doc["extras"]["kiln"]["atlas"]["width"], 256);
  for (const auto& mesh : doc["meshes"])
    for (const auto& prim : mesh["primitives"]) {
      EXPECT_TRUE(prim["attributes"].contains("TEXCOORD_1"));
      EXPECT_TRUE(prim["attributes"].contains("TEXCOORD_0"));  // the box has none: the lightmap UVs
      EXPECT_EQ(prim["extras"]["kiln"]["page"], 0);
    }
  EXPECT_EQ(run_kiln("info -q " + q(out)).exit_code, 0);
}

TEST(CliAtlas, SameInputGivesByteIdenticalOutput) {
  test::TempDir dir;
  const std::string box = q(test::source_dir() / "tests/data/accessors/features.gltf");
  for (const char* packer : {"kdtree", "horizon"}) {
    auto a = run_kiln("atlas -q " + box + " -o " + q(dir.path() / "a.glb") + " --packer " + packer);
    auto b = run_kiln("atlas -q " + box + " -o " + q(dir.path() / "b.glb") + " --packer " + packer);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(test::read_text(dir.path() / "a.glb"), test::read_text(dir.path() / "b.glb")) << packer;
  }
  // --threads 1 gives the atlas of all cores, byte for byte (with --resolution: the density search).
  const std::string room = q(test::source_dir() / "examples/cornell-box/cornell-box.gltf");
  auto many = run_kiln("atlas -q " + room + " -o " + q(dir.path() / "many.glb") + " --packer horizon --resolution 128");
  auto one = run_kiln("atlas -q " + room + " -o " + q(dir.path() / "one.glb") +
                      " --packer horizon --resolution 128 --threads 1");
  ASSERT_EQ(many.exit_code, 0) << many.err;
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(test::read_text(dir.path() / "many.glb"), test::read_text(dir.path() / "one.glb"));
}

TEST(CliAtlas, BadArgumentsAndInputs) {
  test::TempDir dir;
  const std::string box = q(test::source_dir() / "examples/cornell-box/cornell-box.gltf");
  const std::string out = q(dir.path() / "x.glb");
  EXPECT_EQ(run_kiln("atlas " + box).exit_code, 2);  // no -o
  EXPECT_EQ(run_kiln("atlas " + box + " -o " + out + " --packer skyline").exit_code, 2);
  EXPECT_EQ(run_kiln("atlas " + box + " -o " + out + " --resolution 256 --texel-density 10").exit_code, 2);
  EXPECT_EQ(run_kiln("atlas " + box + " -o " + out + " --padding -1").exit_code, 2);
  EXPECT_EQ(run_kiln("atlas " + box + " -o " + out + " --resolution 256 --pack-retries 65").exit_code, 2);
  EXPECT_EQ(run_kiln("atlas " + box + " -o " + out + " --threads -1").exit_code, 2);
  auto bad = run_kiln("atlas " + q(test::source_dir() / "tests/corpus/nan_positions.gltf") + " -o " + out);
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.glb"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "a failed run left files behind";
  // Too dense for the page: kiln lowers the density of what does not fit, and says so.
  auto big = run_kiln("atlas " + box + " -o " + out + " --texel-density 100000 --max-size 64");
  EXPECT_EQ(big.exit_code, 0) << big.err;
  EXPECT_NE(big.err.find("kiln: warning: "), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("raise --max-size"), std::string::npos) << big.err;
}

}  // namespace
}  // namespace kiln
