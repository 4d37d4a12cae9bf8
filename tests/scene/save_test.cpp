// save_glb() on kiln's own test data (no ../shared needed).
#include "roundtrip.h"

namespace kiln::scene {
namespace {

using test_roundtrip::check_round_trip;

TEST(Save, FeaturesRoundTrip) { check_round_trip(test::source_dir() / "tests/data/accessors/features.gltf"); }
TEST(Save, ExternalBufferIsEmbedded) {
  check_round_trip(test::source_dir() / "tests/data/accessors/external_buffer.gltf");
}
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
  std::ofstream(obj)
      << "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nusemtl lamp\nf 1//1 2//1 3//1 4//1\n";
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

TEST(Save, LightmapUvsAndPageLoadBack) {
  // What the runtime reads from a baked scene.glb: TEXCOORD_1 and extras.kiln.page per primitive.
  test::TempDir dir;
  auto scene = load_scene(test::source_dir() / "tests/data/accessors/float_uint32.gltf");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const Instance& inst = scene->instances[0];
  InstanceUpdate u;
  u.instance = 0;
  for (std::uint32_t v = 0; v < inst.positions.size(); ++v) {
    u.vertex_ref.push_back(v);
    u.uv1.push_back(glm::vec2(0.125f * float(v), 0.5f));
  }
  u.indices = inst.indices;
  u.page = 3;
  const auto out = dir.path() / "lightmapped.glb";
  ASSERT_TRUE(save_glb(*scene, {&u, 1}, out).ok());
  auto back = load_scene(out);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->instances.size(), 1u);
  EXPECT_EQ(back->instances[0].lightmap_page, 3);
  ASSERT_EQ(back->instances[0].uv1.size(), inst.positions.size());
  for (std::size_t v = 0; v < inst.positions.size(); ++v) EXPECT_EQ(back->instances[0].uv1[v], u.uv1[v]);
  EXPECT_EQ(scene->instances[0].lightmap_page, -1) << "a scene that was never baked has no page";
}

TEST(Save, CamerasLoadInWorldSpace) {
  // The Cornell box's camera: at (0.278, 0.273, −0.8), turned 180° about +Y, so looking down +Z.
  auto scene = load_scene(test::source_dir() / "examples/cornell-box/cornell-box.gltf");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->cameras.size(), 1u);
  const Camera& c = scene->cameras[0];
  EXPECT_NEAR(c.position.x, 0.278f, 1e-6f);
  EXPECT_NEAR(c.position.y, 0.273f, 1e-6f);
  EXPECT_NEAR(c.position.z, -0.8f, 1e-6f);
  EXPECT_NEAR(c.forward.z, 1.0f, 1e-6f);
  EXPECT_NEAR(c.up.y, 1.0f, 1e-6f);
  EXPECT_NEAR(c.yfov, 0.6860478808f, 1e-6f);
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
