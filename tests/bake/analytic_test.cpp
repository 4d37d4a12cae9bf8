// The bake against analytic answers (docs/bake.md "Accuracy and speed"): point light over a plane, sphere
// light, furnace room, constant sky, AO. Tolerances come from the sample count: exact where the estimator
// has no variance, else a multiple of the standard error measured from two bakes with different seeds
// (so a bias shows up however many samples there are).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

constexpr double kPi = std::numbers::pi;

scene::Scene open_plane(int material_albedo_grey = 0) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f + 0.0f * material_albedo_grey));
  add_quad(s, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);  // 4 m × 4 m at y = 0, facing +y
  return s;
}

BakeOptions exact_options() {
  BakeOptions o;
  o.samples = 1;
  o.texel_samples = 1;  // the texel centre: E is compared at the very point baked
  o.bounces = 0;
  o.stitch_seams = false;
  return o;
}

TEST(BakeAnalytic, PointLightOverPlane) {
  scene::Scene s = open_plane();
  scene::Light light;
  light.type = scene::LightType::point;
  light.intensity = 10.0f;
  light.position = {0.3f, 1.0f, -0.2f};
  s.lights.push_back(light);
  const Baked b = baked_ok(s, 8.0f, exact_options());
  ASSERT_EQ(b.maps.pages.size(), 1u);
  std::size_t n = 0;
  double worst = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::dvec3 p = page.position[i];
    const double h = light.position.y - p.y;
    const double r2 = std::pow(p.x - light.position.x, 2) + std::pow(p.z - light.position.z, 2);
    const double expected = light.intensity * h / std::pow(h * h + r2, 1.5);  // E(r) = I h / (h² + r²)^{3/2}
    worst = std::max(worst, std::fabs(page.irradiance[i].g - expected) / expected);
    EXPECT_NEAR(page.irradiance[i].r, expected, 1e-4 * expected) << "at " << p.x << ", " << p.z;
    ++n;
  });
  EXPECT_GT(n, 900u);  // 32 × 32 texels
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(b.maps.stats.invalid_texels, 0u);
}

TEST(BakeAnalytic, DirectionalLightIsCosineWeighted) {
  scene::Scene s = open_plane();
  scene::Light sun;
  sun.type = scene::LightType::directional;
  sun.intensity = 3.0f;
  sun.color = {1.0f, 0.5f, 0.25f};
  sun.direction = glm::normalize(glm::vec3(1, -2, 0.5));
  s.lights.push_back(sun);
  const Baked b = baked_ok(s, 8.0f, exact_options());
  const double expected = 3.0 * 2.0 / std::sqrt(1 + 4 + 0.25);
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    EXPECT_NEAR(page.irradiance[i].r, expected, 1e-5 * expected);
    EXPECT_NEAR(page.irradiance[i].b, 0.25 * expected, 1e-5 * expected);
    ++n;
  });
  EXPECT_GT(n, 900u);
}

TEST(BakeAnalytic, SphereLightOverPlane) {
  scene::Scene s = open_plane();
  AreaLight sphere;
  sphere.type = AreaLightType::sphere;
  sphere.radius = 0.25f;
  sphere.position = {0.2f, 2.0f, 0.1f};
  sphere.radiance = glm::vec3(5.0f);
  BakeOptions o = exact_options();
  o.samples = 64;
  o.area_lights = {sphere};
  const Baked b = baked_ok(s, 8.0f, o);
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::dvec3 to = glm::dvec3(sphere.position) - glm::dvec3(page.position[i]);
    const double D = glm::length(to), cos_t = to.y / D, R = sphere.radius, L = 5.0;
    const double expected = kPi * L * (R / D) * (R / D) * cos_t;  // E = π L (R/D)² cosθ
    // Each sample is L·cos(ω)·Ω over the cone; cos(ω) spans at most 2 sinθ sinα, so σ ≤ L Ω sinθ sinα.
    const double sin_a = R / D, omega = 2 * kPi * (1 - std::sqrt(1 - sin_a * sin_a));
    const double sigma = L * omega * std::sqrt(1 - cos_t * cos_t) * sin_a;
    EXPECT_NEAR(page.irradiance[i].r, expected, 5.0 * sigma / std::sqrt(64.0) + 1e-5 * expected);
    ++n;
  });
  EXPECT_GT(n, 900u);
}

// A closed room whose walls all have albedo ρ and emit L: E = π L Σ_{k≤B} ρ^k.
Baked furnace(int bounces, std::uint32_t seed, int samples, int texel_samples = 4) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f), glm::vec3(1.0f));
  add_box(s, 0, {-1, -1, -1}, {1, 1, 1}, /*inward=*/true, 2);
  BakeOptions o;
  o.samples = samples;
  o.bounces = bounces;
  o.seed = seed;
  o.texel_samples = texel_samples;
  o.stitch_seams = false;
  return baked_ok(s, 6.0f, o);
}

void check_furnace(int bounces, double expected, double relative_bias_allowed, int texel_samples = 4) {
  const int samples = 64;
  const Baked a = furnace(bounces, 1, samples, texel_samples), b = furnace(bounces, 2, samples, texel_samples);
  ASSERT_FALSE(a.maps.pages.empty());
  const double sigma = noise_sigma(a, b);
  double sum = 0;
  std::size_t n = 0;
  for (const Page& page : a.maps.pages) {
    for (std::size_t i = 0; i < page.state.size(); ++i) {
      if (page.state[i] != TexelState::valid) continue;
      EXPECT_NEAR(page.irradiance[i].g, expected, 6.0 * sigma + relative_bias_allowed * expected) << "texel " << i;
      sum += page.irradiance[i].g;
      ++n;
    }
  }
  ASSERT_GT(n, 500u);
  EXPECT_EQ(a.maps.stats.invalid_texels, 0u);
  // The mean over all texels: its standard error is σ/√n.
  EXPECT_NEAR(sum / n, expected, 5.0 * sigma / std::sqrt(double(n)) + relative_bias_allowed * expected)
      << "sigma " << sigma << " bounces " << bounces;
}

TEST(BakeAnalytic, FurnaceDirectOnly) { check_furnace(0, kPi, 0.0); }
// One point per texel, at its centre: texel centres on a chart's border (and points snapped there) sit on
// the edge where two walls meet; a ray from there must not slip out of the room.
TEST(BakeAnalytic, FurnaceDirectOnlyAtTexelCentres) { check_furnace(0, kPi, 0.0, 1); }
TEST(BakeAnalytic, FurnaceOneBounce) { check_furnace(1, kPi * 1.5, 0.0); }
TEST(BakeAnalytic, FurnaceTwoBounces) { check_furnace(2, kPi * 1.75, 0.0); }
TEST(BakeAnalytic, FurnaceSixteenBouncesWithinTwoPercentOfTwoPi) {
  // Σ_{k≤16} 2^-k = 2 − 2^-16: the truncation alone is 0.0015% of 2π; the issue allows 2%.
  check_furnace(16, 2.0 * kPi * (1.0 - std::ldexp(1.0, -17)), 0.02);
}

TEST(BakeAnalytic, ConstantSkyOverOpenPlane) {
  scene::Scene s = open_plane();
  BakeOptions o;
  o.samples = 16;
  o.bounces = 2;
  o.sky = {0.5f, 1.0f, 2.0f};
  o.ao_distance = 1.0f;
  const Baked b = baked_ok(s, 8.0f, o);
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(page.irradiance[i][c], kPi * o.sky[c], 1e-5 * kPi * o.sky[c]);
    EXPECT_FLOAT_EQ(page.ao[i], 1.0f);
    ++n;
  });
  EXPECT_GT(n, 900u);
}

TEST(BakeAnalytic, AmbientOcclusionIsZeroInsideAClosedBox) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_box(s, 0, {0, 0, 0}, {1, 1, 1}, /*inward=*/true);
  BakeOptions o;
  o.samples = 16;
  o.ao_distance = 5.0f;  // longer than any ray inside the box
  o.sky = glm::vec3(1.0f);
  const Baked b = baked_ok(s, 8.0f, o);
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    EXPECT_EQ(page.ao[i], 0.0f);
    EXPECT_EQ(page.irradiance[i], glm::vec3(0.0f));  // the sky cannot get in
    ++n;
  });
  EXPECT_GT(n, 300u);
}

TEST(BakeAnalytic, AmbientOcclusionOfAPlaneUnderAWideCeiling) {
  // A point at the centre of a floor under an infinite-ish ceiling at height h sees it in every direction
  // within the cone where d = h/cosθ < d_max: with μ binary, AO = 1 − (1 − (h/d_max)²) = (h/d_max)².
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-0.1f, 0, -0.1f}, {0, 0, 0.2f}, {0.2f, 0, 0});          // a small floor, facing up
  add_quad(s, 0, {-500, 1, -500}, {1000, 0, 0}, {0, 0, 1000}, 1, false);  // a huge ceiling, facing down
  BakeOptions o;
  o.samples = 1024;
  o.texel_samples = 1;
  o.ao_distance = 2.0f;
  const Baked b = baked_ok(s, 20.0f, o);
  const double expected = 0.25;  // cos θ < h/d_max happens with probability (h/d_max)² under cosine sampling
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    // Binomial standard error of a fraction p over N samples: √(p(1 − p)/N).
    EXPECT_NEAR(page.ao[i], expected, 5.0 * std::sqrt(expected * (1 - expected) / 1024.0));
  });
}

}  // namespace
}  // namespace kiln::bake::test
