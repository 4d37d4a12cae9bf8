// Directional lightmaps (kiln/bake/directional.h): the fit of the moment, and E reconstructed for normals
// tilted 0–60° from the surface's against the closed forms of a sun, a point light and a constant sky
// over a plane, baked with --directional sh. What the model cannot hold (two suns) is measured too.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"
#include "kiln/bake/directional.h"

namespace kiln::bake::test {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
const glm::vec3 kUp(0.0f, 1.0f, 0.0f);

// Normals tilted by 0–60° from +y in eight azimuths.
std::vector<glm::vec3> tilted_normals() {
  std::vector<glm::vec3> out;
  for (int t = 0; t <= 60; t += 15)
    for (int a = 0; a < 8; ++a) {
      const float th = float(t) * kPi / 180.0f, ph = float(a) * kPi / 4.0f;
      out.push_back({std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)});
    }
  return out;
}

TEST(Directional, TheFitSplitsAMomentIntoSkyAndOneDirection) {
  const glm::vec3 s = glm::normalize(glm::vec3(0.5f, 1.0f, -0.3f));
  for (float alpha : {0.0f, 0.25f, 0.6f, 1.0f}) {
    const glm::vec3 m = (1.0f - alpha) * (2.0f / 3.0f) * kUp + alpha * s;
    const DirectionalFit fit = fit_directional(m, kUp);
    EXPECT_NEAR(fit.alpha, alpha, 1e-4f);
    if (alpha > 0.0f) {
      EXPECT_NEAR(glm::dot(fit.direction, s), 1.0f, 1e-4f);
    }
  }
  // Noise can give a moment no mixture makes (longer than 1, or shorter than a sky's): the fit clamps and
  // the reconstruction stays finite and non-negative for every normal.
  for (const glm::vec3& m : {glm::vec3(0.0f), glm::vec3(0.9f, 0.9f, 0.0f), glm::vec3(0.0f, -0.5f, 0.0f)}) {
    const DirectionalFit fit = fit_directional(m, kUp);
    for (const glm::vec3& n : tilted_normals()) {
      const float e = reconstruct_irradiance(1.0f, fit, kUp, n);
      EXPECT_TRUE(std::isfinite(e));
      EXPECT_GE(e, 0.0f);
    }
    EXPECT_NEAR(reconstruct_irradiance(1.0f, fit, kUp, kUp), 1.0f, 1e-5f);  // the baked normal gets E
  }
}

BakeOptions directional_options(int samples) {
  BakeOptions o;
  o.samples = samples;
  o.min_samples = samples;
  o.bounces = 0;
  o.directional = Directional::sh;
  o.stitch_seams = false;
  return o;
}

scene::Scene plane() {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);  // 4 m × 4 m at y = 0, facing +y
  return s;
}

// The worst relative error of the reconstructed E over the tilted normals and the valid texels within
// `radius` of the origin, against `exact(position, normal)` (per channel: red).
template <class Exact>
float worst_error(const Baked& b, float radius, Exact exact) {
  float worst = 0.0f;
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i];
    if (p.x * p.x + p.z * p.z > radius * radius) return;
    const DirectionalFit fit = fit_directional(page.direction[i][0], page.normal[i]);
    for (const glm::vec3& nn : tilted_normals()) {
      const float want = exact(p, nn), got = reconstruct_irradiance(page.irradiance[i].r, fit, page.normal[i], nn);
      worst = std::max(worst, std::fabs(got - want) / std::max(want, 1e-3f * page.irradiance[i].r));
    }
    ++n;
  });
  EXPECT_GT(n, 50u);
  std::printf("worst error of E over %zu texels and normals tilted up to 60°: %.3f%%\n", n, 100.0f * worst);
  return worst;
}

TEST(Directional, ASunIsReconstructedExactlyForTiltedNormals) {
  scene::Scene s = plane();
  scene::Light sun;
  sun.type = scene::LightType::directional;
  sun.intensity = 3.0f;
  sun.direction = glm::normalize(glm::vec3(1, -2, 0.5));
  s.lights.push_back(sun);
  const Baked b = baked_ok(s, 8.0f, directional_options(16));
  const float err = worst_error(b, 1.5f, [&](glm::vec3, glm::vec3 n) {
    return 3.0f * std::max(0.0f, glm::dot(n, -sun.direction));
  });
  EXPECT_LT(err, 1e-3f);
}

TEST(Directional, APointLightIsReconstructedExactlyForTiltedNormals) {
  scene::Scene s = plane();
  scene::Light light;
  light.type = scene::LightType::point;
  light.intensity = 10.0f;
  light.position = {0.3f, 1.0f, -0.2f};
  s.lights.push_back(light);
  BakeOptions o = directional_options(16);
  o.texel_samples = 1;  // the texel centre: E is compared at the very point baked
  const Baked b = baked_ok(s, 8.0f, o);
  const float err = worst_error(b, 1.5f, [&](glm::vec3 p, glm::vec3 n) {
    const glm::vec3 to = light.position - p;
    return light.intensity * std::max(0.0f, glm::dot(n, glm::normalize(to))) / glm::dot(to, to);
  });
  EXPECT_LT(err, 1e-3f);
}

TEST(Directional, AConstantSkyIsReconstructedWithinItsNoise) {
  // E(n') = π L (1 + n·n') / 2 for a sky over the whole plane; the moment's noise at 1024 samples is
  // about 1% of its length.
  const Baked b = baked_ok(plane(), 8.0f, [] {
    BakeOptions o = directional_options(1024);
    o.sky = glm::vec3(1.0f);
    return o;
  }());
  const float err = worst_error(b, 1.5f, [](glm::vec3, glm::vec3 n) { return kPi * 0.5f * (1.0f + n.y); });
  EXPECT_LT(err, 0.03f);
}

TEST(Directional, TwoSunsReadAsOneBetweenThem) {
  // What one direction and a sky cannot hold: two equal suns 45° either side of the normal. The figure
  // docs/bake.md quotes is the worst error over normals tilted up to 60°.
  scene::Scene s = plane();
  for (float x : {-1.0f, 1.0f}) {
    scene::Light sun;
    sun.type = scene::LightType::directional;
    sun.intensity = 1.0f;
    sun.direction = glm::normalize(glm::vec3(x, -1, 0));
    s.lights.push_back(sun);
  }
  const Baked b = baked_ok(s, 8.0f, directional_options(16));
  const float err = worst_error(b, 1.5f, [](glm::vec3, glm::vec3 n) {
    const float r = std::sqrt(0.5f);
    return std::max(0.0f, r * (n.x + n.y)) + std::max(0.0f, r * (n.y - n.x));
  });
  std::printf("two suns 90° apart: worst error of E for normals tilted up to 60°: %.1f%%\n", 100.0f * err);
  EXPECT_GT(err, 0.05f);  // the model's limit is real: it is not exact here
  EXPECT_LT(err, 0.5f);
}

}  // namespace
}  // namespace kiln::bake::test
