// Every legal encoding of the same unit square (component types, normalization, sparse, strides, strips,
// fans, node hierarchies, mirroring, external/multiple buffers, GLB) loads to the same world triangles.
// The files and their expected answer are made by tests/data/accessors/make_accessor_scenes.py.
#include <algorithm>
#include <array>

#include <nlohmann/json.hpp>

#include "kiln/scene/load.h"
#include "test_util.h"

namespace kiln::scene {
namespace {

using Tri = std::array<glm::vec3, 3>;

// The same triangle with the same winding, starting at its lexicographically smallest vertex.
Tri canonical(Tri t) {
  auto less = [](const glm::vec3& a, const glm::vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  int first = 0;
  for (int i = 1; i < 3; ++i)
    if (less(t[i], t[first])) first = i;
  std::rotate(t.begin(), t.begin() + first, t.end());
  return t;
}

nlohmann::json expected() {
  return nlohmann::json::parse(test::read_text(test::source_dir() / "tests/data/accessors/expected.json"));
}

class AccessorSuite : public ::testing::TestWithParam<std::string> {};

TEST_P(AccessorSuite, LoadsToTheUnitSquare) {
  const auto exp = expected();
  const auto path = test::source_dir() / "tests/data/accessors" / GetParam();
  auto scene = load_scene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;

  std::vector<Tri> want;
  for (const auto& t : exp["triangles"]) {
    Tri tri;
    for (int v = 0; v < 3; ++v) tri[v] = glm::vec3(t[v][0].get<float>(), t[v][1].get<float>(), t[v][2].get<float>());
    want.push_back(canonical(tri));
  }
  std::vector<Tri> got;
  for (const auto& inst : scene->instances) {
    ASSERT_EQ(inst.normals.size(), inst.positions.size());
    ASSERT_EQ(inst.uv0.size(), inst.positions.size());
    for (std::size_t i = 0; i < inst.positions.size(); ++i) {
      const glm::vec3 p = inst.positions[i];
      EXPECT_NEAR(inst.normals[i].x, 0.0f, 1e-4f);
      EXPECT_NEAR(inst.normals[i].y, 0.0f, 1e-4f);
      EXPECT_NEAR(inst.normals[i].z, 1.0f, 1e-4f);
      EXPECT_NEAR(inst.uv0[i].x, p.x, 1e-4f) << "u = x at vertex " << i;
      EXPECT_NEAR(inst.uv0[i].y, 1.0f - p.y, 1e-4f) << "v = 1 - y at vertex " << i;
    }
    for (std::size_t t = 0; t < inst.triangle_count(); ++t) {
      got.push_back(canonical({inst.positions[inst.indices[3 * t]], inst.positions[inst.indices[3 * t + 1]],
                               inst.positions[inst.indices[3 * t + 2]]}));
    }
  }
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t t = 0; t < want.size(); ++t)
    for (int v = 0; v < 3; ++v)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[t][v][c], want[t][v][c], 1e-5f) << "triangle " << t << " vertex " << v;
}

std::vector<std::string> suite_files() {
  std::vector<std::string> files;
  const auto exp = expected();
  for (auto& [name, description] : exp["files"].items()) files.push_back(name);
  return files;
}

INSTANTIATE_TEST_SUITE_P(Files, AccessorSuite, ::testing::ValuesIn(suite_files()),
                         [](const auto& test_info) { return test::param_name(test_info.param); });

TEST(AccessorSuiteFiles, CoverEveryAccessorFeature) {
  // A guard against the suite silently shrinking: these encodings must all be in it.
  auto files = suite_files();
  for (const char* f :
       {"indices_ubyte.gltf", "indices_ushort.gltf", "float_uint32.gltf", "texcoord_ubyte_norm.gltf",
        "texcoord_ushort_norm.gltf", "quantized_position_short.gltf", "normal_byte_norm.gltf", "sparse_positions.gltf",
        "sparse_no_bufferview.gltf", "strip.gltf", "fan.gltf", "hierarchy_trs.gltf", "hierarchy_matrix.gltf",
        "mirrored.gltf", "external_buffer.gltf", "binary.glb", "interleaved_stride.gltf"}) {
    EXPECT_NE(std::find(files.begin(), files.end(), f), files.end()) << f;
  }
}

}  // namespace
}  // namespace kiln::scene
