// save_glb() on kiln's own test data (no ../shared needed).
#include "roundtrip.h"

namespace kiln::scene {
namespace {

using test_roundtrip::check_round_trip;

TEST(Save, FeaturesRoundTrip) { check_round_trip(test::source_dir() / "tests/data/accessors/features.gltf"); }
TEST(Save, ExternalBufferIsEmbedded) { check_round_trip(test::source_dir() / "tests/data/accessors/external_buffer.gltf"); }
TEST(Save, SparseAndQuantizedAttributesAreCopied) {
  check_round_trip(test::source_dir() / "tests/data/accessors/sparse_positions.gltf");
  check_round_trip(test::source_dir() / "tests/data/accessors/quantized_position_short.gltf");
  check_round_trip(test::source_dir() / "tests/data/accessors/interleaved_stride.gltf");
}
TEST(Save, StripsBecomeLists) { check_round_trip(test::source_dir() / "tests/data/accessors/strip.gltf"); }
TEST(Save, MirroredNodeKeepsItsWinding) { check_round_trip(test::source_dir() / "tests/data/accessors/mirrored.gltf"); }
TEST(Save, CornellBoxExample) { check_round_trip(test::source_dir() / "examples/cornell-box/cornell-box.gltf"); }

TEST(Save, SharedMeshGetsACopyPerNode) {
  // Two nodes drawing the same mesh: each lightmapped node needs its own lightmap space.
  test::TempDir dir;
  std::string json = test::read_text(test::source_dir() / "tests/data/accessors/float_uint32.gltf");
  auto doc = nlohmann::json::parse(json);
  doc["nodes"].push_back({{"mesh", 0}, {"translation", {0.0, 0.0, 2.0}}, {"name", "second"}});
  doc["scenes"][0]["nodes"].push_back(int(doc["nodes"].size()) - 1);
  auto path = dir.path() / "shared_mesh.gltf";
  std::ofstream(path) << doc.dump();
  auto scene = load_scene(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->instances.size(), 2u);
  EXPECT_EQ(scene->instances[0].mesh, scene->instances[1].mesh);
  check_round_trip(path);
}

TEST(Save, ObjSceneBecomesAGltfDocument) {
  test::TempDir dir;
  auto obj = dir.path() / "quad.obj";
  std::ofstream(dir.path() / "quad.mtl") << "newmtl lamp\nKd 0.5 0.5 0.5\nKe 4 2 1\n";
  std::ofstream(obj) << "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nusemtl lamp\nf 1//1 2//1 3//1 4//1\n";
  check_round_trip(obj);
  auto scene = load_scene(obj);
  ASSERT_TRUE(scene.ok());
  auto out = dir.path() / "quad.glb";
  ASSERT_TRUE(save_glb(*scene, {}, out).ok());
  auto back = load_scene(out);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->materials.size(), 1u);
  EXPECT_NEAR(back->materials[0].emissive.x, 4.0f, 1e-5f);  // through KHR_materials_emissive_strength
  EXPECT_NEAR(back->materials[0].emissive.y, 2.0f, 1e-5f);
  EXPECT_NEAR(back->materials[0].emissive.z, 1.0f, 1e-5f);
  EXPECT_EQ(back->triangle_count(), 2u);
}

TEST(Save, UnwritableOutputIsAnIoError) {
  auto scene = load_scene(test::source_dir() / "tests/data/accessors/float_uint32.gltf");
  ASSERT_TRUE(scene.ok());
  auto r = save_glb(*scene, {}, "/proc/kiln-cannot-write-here/scene.glb");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace kiln::scene
