// Lights, materials, textures and per-node settings of tests/data/accessors/features.gltf (values in
// expected.json "features").
#include <cmath>

#include "kiln/scene/load.h"
#include "test_util.h"

namespace kiln::scene {
namespace {

const Scene& features() {
  static Scene scene = [] {
    auto s = load_scene(test::source_dir() / "tests/data/accessors/features.gltf");
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return s.ok() ? std::move(*s) : Scene{};
  }();
  return scene;
}

const Material& material(const std::string& name) {
  for (const auto& m : features().materials)
    if (m.name == name) return m;
  ADD_FAILURE() << "no material " << name;
  static Material none;
  return none;
}

const Instance& instance_of_node(const std::string& prefix) {
  for (const auto& inst : features().instances)
    if (inst.name.rfind(prefix + "/", 0) == 0) return inst;
  ADD_FAILURE() << "no instance " << prefix;
  static Instance none;
  return none;
}

void expect_vec(const glm::vec3& got, const glm::vec3& want, float tol = 1e-5f) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

TEST(Features, PunctualLightsInWorldSpace) {
  const auto& lights = features().lights;
  ASSERT_EQ(lights.size(), 3u);
  const Light& point = lights[0];
  EXPECT_EQ(point.type, LightType::point);
  expect_vec(point.position, {0, 2, 0});
  expect_vec(point.color, {1, 0.5f, 0.25f});
  EXPECT_FLOAT_EQ(point.intensity, 10.0f);
  EXPECT_FLOAT_EQ(point.range, 5.0f);

  const Light& spot = lights[1];
  EXPECT_EQ(spot.type, LightType::spot);
  expect_vec(spot.position, {1, 3, 0});
  expect_vec(spot.direction, {0, -1, 0});  // node rotated -90° about X: local -Z points down
  EXPECT_FLOAT_EQ(spot.intensity, 20.0f);
  EXPECT_FLOAT_EQ(spot.range, 0.0f);  // absent: infinite
  EXPECT_FLOAT_EQ(spot.inner_cone_angle, 0.3f);
  EXPECT_FLOAT_EQ(spot.outer_cone_angle, 0.6f);

  const Light& sun = lights[2];
  EXPECT_EQ(sun.type, LightType::directional);
  expect_vec(sun.direction, {0, 0, -1});
  EXPECT_FLOAT_EQ(sun.intensity, 3.0f);
}

TEST(Features, EmissiveStrengthMultipliesTheFactor) {
  const Material& m = material("emissive");
  expect_vec(m.emissive, {5, 5, 5});
  EXPECT_TRUE(m.emits());
}

TEST(Features, AlphaMaskAndCutoff) {
  const Material& m = material("mask");
  EXPECT_EQ(m.alpha_mode, AlphaMode::mask);
  EXPECT_FLOAT_EQ(m.alpha_cutoff, 0.3f);
  EXPECT_EQ(material("emissive").alpha_mode, AlphaMode::opaque);
}

TEST(Features, MetalHasNoDiffuseAlbedo) {
  expect_vec(material("metal").albedo(), {0, 0, 0});
  expect_vec(material("mask").albedo(), {1, 1, 1});
}

// sRGB 8-bit code value → linear, the IEC 61966-2-1 curve.
float srgb_to_linear(int code) {
  double c = code / 255.0;
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

TEST(Features, BaseColourTextureIsDecodedToLinear) {
  const Material& m = material("textured");
  ASSERT_TRUE(m.base_color_texture.valid());
  EXPECT_EQ(m.base_color_texture.wrap_s, WrapMode::clamp_to_edge);
  const Image& img = features().images[m.base_color_texture.image];
  ASSERT_EQ(img.width, 2);
  ASSERT_EQ(img.height, 2);
  ASSERT_EQ(img.texels.size(), 4u);
  const glm::vec4 want[4] = {{1, 0, 0, 1},
                             {0, 1, 0, 1},
                             {0, 0, 1, 1},
                             {srgb_to_linear(188), srgb_to_linear(188), srgb_to_linear(188), 128 / 255.0f}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(img.texels[i][c], want[i][c], 2e-3f) << "texel " << i << " channel " << c;
  // 188 is ~0.5 in linear light, and alpha stays linear: not converted.
  EXPECT_NEAR(img.texels[3].x, 0.5029f, 1e-3f);
  EXPECT_NEAR(img.texels[3].w, 0.50196f, 1e-4f);
}

TEST(Features, NodeExtrasControlLightmapping) {
  EXPECT_FALSE(instance_of_node("excluded").lightmapped);
  EXPECT_TRUE(instance_of_node("scaled").lightmapped);
  EXPECT_FLOAT_EQ(instance_of_node("scaled").lightmap_scale, 2.0f);
  EXPECT_FLOAT_EQ(instance_of_node("emissive").lightmap_scale, 1.0f);
}

TEST(Features, PrimitivesWithoutMaterialGetKilnsDefault) {
  const Instance& inst = instance_of_node("excluded");
  const Material& m = features().materials[inst.material];
  EXPECT_EQ(m.name, "kiln_default");
  expect_vec(m.albedo(), {0.8f, 0.8f, 0.8f});
}

TEST(Features, NodeTranslationsReachWorldPositions) {
  const Instance& inst = instance_of_node("scaled");
  Bounds b;
  for (const auto& p : inst.positions) b.extend(glm::dvec3(p));
  EXPECT_NEAR(b.min.x, 4.5, 1e-6);
  EXPECT_NEAR(b.max.x, 5.5, 1e-6);
}

}  // namespace
}  // namespace kiln::scene

namespace kiln::scene {
namespace {

TEST(Features, ProbeNodesFromExtras) {
  auto s = load_scene(test::source_dir() / "examples/pipeline/lit-room.gltf");
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->probe_nodes.size(), 2u);
  EXPECT_EQ(s->probe_nodes[0].name, "probe_centre");
  EXPECT_FALSE(s->probe_nodes[0].reflection);
  EXPECT_EQ(s->probe_nodes[0].position, glm::vec3(0.0f, 1.4f, 0.5f));
  EXPECT_EQ(s->probe_nodes[1].name, "mirror_probe");
  EXPECT_TRUE(s->probe_nodes[1].reflection);
}

}  // namespace
}  // namespace kiln::scene
