// The OBJ reader on small hand-written files.
#include "kiln/scene/load.h"
#include "kiln/scene/stats.h"
#include "test_util.h"

namespace kiln::scene {
namespace {

TEST(Obj, PolygonsAreFanTriangulatedAndUvsFlipped) {
  test::TempDir dir;
  auto path = dir.path() / "pentagon.obj";
  std::ofstream(path) << "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\n"
                         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 1\nvt 0 1\n"
                         "f 1/1 2/2 3/3 4/4 5/5\n";
  auto scene = load_scene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->instances.size(), 1u);
  const Instance& inst = scene->instances[0];
  ASSERT_EQ(inst.triangle_count(), 3u);
  // Fan from the first corner: (0,1,2), (0,2,3), (0,3,4).
  const std::uint32_t want[] = {0, 1, 2, 0, 2, 3, 0, 3, 4};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(inst.indices[i], want[i]);
  ASSERT_EQ(inst.uv0.size(), 5u);
  EXPECT_FLOAT_EQ(inst.uv0[2].y, 0.0f);  // OBJ v = 1 is glTF v = 0
  EXPECT_FLOAT_EQ(inst.uv0[0].y, 1.0f);
  EXPECT_TRUE(inst.normals.empty());
  EXPECT_EQ(scene->materials[inst.material].name, "kiln_default");
}

TEST(Obj, MaterialsAndGroupsMakeInstances) {
  test::TempDir dir;
  std::ofstream(dir.path() / "m.mtl") << "newmtl red\nKd 1 0 0\nnewmtl lamp\nKd 0 0 0\nKe 2 2 2\n";
  auto path = dir.path() / "two.obj";
  std::ofstream(path) << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                         "g a\nusemtl red\nf 1 2 3\nusemtl lamp\nf 1 3 4\ng b\nusemtl red\nf 1 3 4\n";
  auto scene = load_scene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->instances.size(), 3u);
  auto stats = compute_stats(*scene);
  EXPECT_EQ(stats.emissive_triangles, 1u);
  EXPECT_NEAR(stats.emitted_power.x, M_PI * 2.0 * 0.5, 1e-6);  // π L A
}

}  // namespace
}  // namespace kiln::scene
