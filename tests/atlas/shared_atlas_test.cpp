// Every scene in ../shared/scenes, both packers: no overlap, padding held (independent rasterizer),
// no flipped triangle, valid UVs.
#include <algorithm>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "kiln/atlas/atlas.h"
#include "kiln/scene/load.h"
#include "overlap_checker.h"
#include "test_util.h"

namespace kiln::atlas {
namespace {

std::vector<std::string> shared_scene_files() {
  std::vector<std::string> files;
  if (!std::filesystem::is_directory(kiln::test::shared_scenes())) return files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kiln::test::shared_scenes())) {
    std::string ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb" || ext == ".obj") {
      files.push_back(std::filesystem::relative(e.path(), kiln::test::shared_scenes()).string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A shared scene and its lightmapped instances as atlas inputs (which view the scene's arrays); none,
// with a failure, when it does not load.
struct LoadedMeshes {
  scene::Scene scene;
  std::vector<MeshInput> in;
};
LoadedMeshes lightmapped_meshes(const std::filesystem::path& path) {
  scene::LoadOptions lo;
  lo.decode_images = false;
  auto s = scene::load_scene(path, lo);
  LoadedMeshes out;
  if (!s.ok()) {
    ADD_FAILURE() << path << ": " << s.error().message;
    return out;
  }
  out.scene = std::move(*s);
  for (const auto& inst : out.scene.instances)
    if (inst.lightmapped) out.in.push_back({inst.positions, inst.indices, inst.lightmap_scale});
  return out;
}

class SharedScenesAtlas : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedScenesAtlas, BothPackers) {
  KILN_REQUIRE_SHARED_SCENES();
  const LoadedMeshes loaded = lightmapped_meshes(kiln::test::shared_scenes() / GetParam());
  const std::vector<MeshInput>& in = loaded.in;
  ASSERT_FALSE(in.empty());
  for (Packer p : {Packer::kdtree, Packer::horizon}) {
    SCOPED_TRACE(std::string(to_string(p)));
    AtlasOptions o;
    o.resolution = 512;
    o.packer = p;
    auto a = build_atlas(in, o);
    ASSERT_TRUE(a.ok()) << a.error().message;
    auto check = test::check_atlas(*a);
    EXPECT_EQ(check.overlaps, 0u);
    EXPECT_EQ(check.padding_violations, 0u);
    EXPECT_GT(check.covered_texels, 0u);
    EXPECT_EQ(a->stats.flipped_triangles, 0u);
    EXPECT_EQ(a->pages, 1);
    EXPECT_LT(a->stats.stretch_l2, 1.1);
    for (const auto& m : a->meshes)
      for (const auto& uv : m.uv) ASSERT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1);
  }
}

// The refinement after the density search (pack_retries) keeps what the search found or raises it, never
// lowers it, and on the living room's 124 charts it raises the density by a step at least (the
// utilization 77.5% → 81.5% at 1024²).
TEST(SharedScenesAtlasRefinement, RaisesTheDensityOnTheLivingRoom) {
  KILN_REQUIRE_SHARED_SCENES();
  const LoadedMeshes loaded = lightmapped_meshes(kiln::test::shared_scenes() / "living-room-godot/living_room.glb");
  const std::vector<MeshInput>& in = loaded.in;
  ASSERT_FALSE(in.empty());
  AtlasOptions o;
  o.resolution = 1024;
  o.packer = Packer::horizon;
  o.pack_retries = 0;
  auto plain = build_atlas(in, o);
  o.pack_retries = 8;
  auto refined = build_atlas(in, o);
  ASSERT_TRUE(plain.ok() && refined.ok());
  EXPECT_GE(refined->texel_density, plain->texel_density * 1.005 * (1.0 - 1e-9));
  EXPECT_GT(refined->stats.utilization, plain->stats.utilization + 0.005);
  EXPECT_GT(refined->stats.packs, plain->stats.packs);
  auto check = test::check_atlas(*refined);
  EXPECT_EQ(check.overlaps, 0u);
  EXPECT_EQ(check.padding_violations, 0u);
}

// Rasterizing, unfolding and the horizon packer's search of wide charts run on as many threads as there
// are; the density search and the refinement are sequential, and the atlas must not depend on the
// thread count. Both scenes go through the refinement (the living room's raises its density).
TEST(SharedScenesAtlasRefinement, SameAtlasWithOneThreadOrMany) {
  KILN_REQUIRE_SHARED_SCENES();
  for (const char* scene : {"living-room-godot/living_room.glb", "collision-world-threejs/collision-world.glb"}) {
    const LoadedMeshes loaded = lightmapped_meshes(kiln::test::shared_scenes() / scene);
    const std::vector<MeshInput>& in = loaded.in;
    ASSERT_FALSE(in.empty()) << scene;
    auto run = [&](int threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      AtlasOptions o;
      o.resolution = 1024;
      o.packer = Packer::horizon;
      return build_atlas(in, o);
    };
    auto one = run(1), many = run(4);
    ASSERT_TRUE(one.ok() && many.ok()) << scene;
    EXPECT_EQ(one->texel_density, many->texel_density) << scene;
    ASSERT_EQ(one->meshes.size(), many->meshes.size()) << scene;
    for (std::size_t m = 0; m < one->meshes.size(); ++m) {
      EXPECT_EQ(one->meshes[m].indices, many->meshes[m].indices) << scene;
      ASSERT_EQ(one->meshes[m].uv.size(), many->meshes[m].uv.size()) << scene;
      EXPECT_EQ(std::memcmp(one->meshes[m].uv.data(), many->meshes[m].uv.data(),
                            one->meshes[m].uv.size() * sizeof(glm::vec2)),
                0)
          << scene << " mesh " << m;
    }
  }
}

// Without ../shared the list is empty; one placeholder instance then reports the skip.
std::vector<std::string> files_or_placeholder() {
  auto f = shared_scene_files();
  if (f.empty()) f.push_back("absent");
  return f;
}

INSTANTIATE_TEST_SUITE_P(Scenes, SharedScenesAtlas, ::testing::ValuesIn(files_or_placeholder()),
                         [](const auto& param_info) { return kiln::test::param_name(param_info.param); });

}  // namespace
}  // namespace kiln::atlas
