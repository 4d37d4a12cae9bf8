// Every scene in ../shared/scenes, both packers: no overlap, padding held (independent rasterizer),
// no flipped triangle, valid UVs.
#include <filesystem>

#include <gtest/gtest.h>

#include "kiln/atlas/atlas.h"
#include "kiln/scene/load.h"
#include "overlap_checker.h"
#include "test_util.h"

namespace kiln::atlas {
namespace {

TEST(SharedScenesAtlas, BothPackersOnEveryScene) {
  KILN_REQUIRE_SHARED_SCENES();
  int scenes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kiln::test::shared_scenes())) {
    std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb" && ext != ".obj") continue;
    scene::LoadOptions lo;
    lo.decode_images = false;
    auto s = scene::load_scene(e.path(), lo);
    ASSERT_TRUE(s.ok()) << s.error().message;
    std::vector<MeshInput> in;
    for (const auto& inst : s->instances)
      if (inst.lightmapped) in.push_back({inst.positions, inst.indices, inst.lightmap_scale});
    for (Packer p : {Packer::kdtree, Packer::horizon}) {
      SCOPED_TRACE(e.path().string() + " " + std::string(to_string(p)));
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
    ++scenes;
  }
  EXPECT_GE(scenes, 11);
}

}  // namespace
}  // namespace kiln::atlas
