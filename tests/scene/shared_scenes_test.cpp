// Every scene in ../shared/scenes loads, round-trips through save_glb, and the McGuire Cornell box loads
// to the same geometry, materials and emitters from its .obj and its .glb.
#include <algorithm>
#include <array>

#include "kiln/scene/stats.h"
#include "roundtrip.h"

namespace kiln::scene {
namespace {

std::vector<std::filesystem::path> shared_scene_files() {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(test::shared_scenes())) return files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::shared_scenes())) {
    std::string ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb" || ext == ".obj") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SharedScenes, EverySceneLoads) {
  KILN_REQUIRE_SHARED_SCENES();
  auto files = shared_scene_files();
  EXPECT_GE(files.size(), 11u);
  for (const auto& f : files) {
    auto scene = load_scene(f);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_GT(scene->triangle_count(), 0u) << f;
    auto stats = compute_stats(*scene);
    EXPECT_FALSE(stats.bounds.empty()) << f;
  }
}

TEST(SharedScenes, EverySceneRoundTrips) {
  KILN_REQUIRE_SHARED_SCENES();
  for (const auto& f : shared_scene_files()) test_roundtrip::check_round_trip(f);
}

bool has_warning(const Scene& s, const std::string& code) {
  return std::any_of(s.warnings.begin(), s.warnings.end(), [&](const Diagnostic& d) { return d.code == code; });
}

TEST(SharedScenes, NvproProblemsAreWarnings) {
  KILN_REQUIRE_SHARED_SCENES();
  auto scene = load_scene(test::shared_scenes() / "cornell-box-nvpro/cornellBox.gltf");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_TRUE(has_warning(*scene, "missing_image"));
  EXPECT_TRUE(has_warning(*scene, "emissive_out_of_range"));
  // The emissive cube is taken at face value: factor 10.
  bool found = false;
  for (const auto& m : scene->materials) found |= m.emissive == glm::vec3(10.0f);
  EXPECT_TRUE(found);
}

using Tri = std::array<glm::vec3, 3>;

// Triangles per material name, each starting at its smallest vertex, sorted.
std::map<std::string, std::vector<Tri>> triangles_by_material(const Scene& s) {
  std::map<std::string, std::vector<Tri>> out;
  auto less = [](const glm::vec3& a, const glm::vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  for (const auto& inst : s.instances) {
    for (std::size_t t = 0; t < inst.triangle_count(); ++t) {
      Tri tri{inst.positions[inst.indices[3 * t]], inst.positions[inst.indices[3 * t + 1]],
              inst.positions[inst.indices[3 * t + 2]]};
      int first = 0;
      for (int i = 1; i < 3; ++i)
        if (less(tri[i], tri[first])) first = i;
      std::rotate(tri.begin(), tri.begin() + first, tri.end());
      out[s.materials[inst.material].name].push_back(tri);
    }
  }
  for (auto& [name, tris] : out) {
    std::sort(tris.begin(), tris.end(), [&](const Tri& a, const Tri& b) {
      for (int v = 0; v < 3; ++v) {
        if (less(a[v], b[v])) return true;
        if (less(b[v], a[v])) return false;
      }
      return false;
    });
  }
  return out;
}

TEST(SharedScenes, McGuireObjAndGlbAgree) {
  KILN_REQUIRE_SHARED_SCENES();
  auto obj = load_scene(test::shared_scenes() / "cornell-box-mcguire/CornellBox-Original.obj");
  auto glb = load_scene(test::shared_scenes() / "cornell-box-mcguire/CornellBox-Original.glb");
  ASSERT_TRUE(obj.ok()) << obj.error().message;
  ASSERT_TRUE(glb.ok()) << glb.error().message;
  EXPECT_EQ(obj->triangle_count(), glb->triangle_count());

  auto a = triangles_by_material(*obj), b = triangles_by_material(*glb);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, tris] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    ASSERT_EQ(tris.size(), b[name].size()) << name;
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(tris[t][v][c], b[name][t][v][c], 1e-6f) << name << " triangle " << t;
  }
  for (const auto& ma : obj->materials) {
    auto it = std::find_if(glb->materials.begin(), glb->materials.end(),
                           [&](const Material& m) { return m.name == ma.name; });
    ASSERT_NE(it, glb->materials.end()) << ma.name;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(ma.albedo()[c], it->albedo()[c], 1e-6f) << ma.name;
      EXPECT_NEAR(ma.emissive[c], it->emissive[c], 1e-3f * std::max(1.0f, ma.emissive[c])) << ma.name;
    }
  }
  auto sa = compute_stats(*obj), sb = compute_stats(*glb);
  EXPECT_EQ(sa.emissive_triangles, 2u);
  EXPECT_EQ(sa.emissive_triangles, sb.emissive_triangles);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sa.emitted_power[c], sb.emitted_power[c], 1e-3 * sa.emitted_power[c]);
}

}  // namespace
}  // namespace kiln::scene
