// SH9 projection and irradiance against analytic answers: the constant map (E = π L), the basis's
// orthonormality, the addition theorem for a single direction, the one-pixel map spot1Lux.hdr.
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/environment.h"
#include "kiln/probes/sh.h"
#include "test_util.h"

namespace kiln::probes {
namespace {

// The order-2 clamped-cosine irradiance of a direction d0 carrying Φ, by the addition theorem:
// E₂(n) = Φ Σ_l Â_l (2l + 1)/(4π) P_l(n·d0). Independent of the basis constants.
double band_limited_delta(double phi, double cos_angle) {
  const double t = cos_angle;
  const double p[3] = {1.0, t, 0.5 * (3.0 * t * t - 1.0)};
  const double a[3] = {M_PI, 2.0 * M_PI / 3.0, M_PI / 4.0};
  double e = 0.0;
  for (int l = 0; l < 3; ++l) e += a[l] * (2 * l + 1) / (4.0 * M_PI) * p[l];
  return phi * e;
}

std::vector<glm::dvec3> test_directions() {
  std::vector<glm::dvec3> d;
  for (int i = 0; i < 50; ++i) {  // a Fibonacci sphere
    double z = 1.0 - 2.0 * (i + 0.5) / 50.0, r = std::sqrt(1.0 - z * z), phi = i * 2.399963229728653;
    d.emplace_back(r * std::cos(phi), z, r * std::sin(phi));
  }
  return d;
}

TEST(Equirect, MappingRoundTripsAndFollowsDesign) {
  // +Y is the top row; −Z is the centre column (u = 0.5); +X is u = 0.75.
  EXPECT_NEAR(direction_to_equirect({0, 1, 0}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(direction_to_equirect({0, 0, -1}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(direction_to_equirect({1, 0, 0}).x, 0.75f, 1e-6f);
  for (const auto& d : test_directions()) {
    glm::vec3 back = equirect_to_direction(direction_to_equirect(glm::vec3(d)));
    EXPECT_NEAR(glm::length(glm::dvec3(back) - d), 0.0, 1e-5);
  }
}

TEST(Equirect, TexelSolidAnglesSumToTheSphere) {
  auto map = constant_equirect(64, 32, glm::vec3(1));
  double sum = 0.0;
  for (int y = 0; y < map.height; ++y) sum += texel_solid_angle(map, y) * map.width;
  EXPECT_NEAR(sum, 4.0 * M_PI, 1e-12);
}

TEST(SH, ConstantMapGivesPiL) {
  const glm::vec3 L(1.0f, 2.0f, 0.5f);
  SH9 sh = project(constant_equirect(256, 128, L));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sh.c[0][c], 2.0 * std::sqrt(M_PI) * L[c], 1e-3 * L[c]);
  for (int k = 1; k < 9; ++k) EXPECT_NEAR(glm::length(sh.c[k]), 0.0, 1e-3) << "coefficient " << k;
  for (const auto& n : test_directions()) {
    glm::dvec3 e = irradiance(sh, n);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], M_PI * L[c], 2e-3 * M_PI * L[c]);
  }
}

TEST(SH, BasisIsOrthonormal) {
  // ∫ Y_i Y_j dω by a fine midpoint rule over the equirect grid.
  auto map = constant_equirect(512, 256, glm::vec3(1));
  double gram[9][9] = {};
  for (int y = 0; y < map.height; ++y) {
    double omega = texel_solid_angle(map, y);
    for (int x = 0; x < map.width; ++x) {
      auto b = sh_basis(glm::dvec3(texel_direction(map, x, y)));
      for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j) gram[i][j] += b[i] * b[j] * omega;
    }
  }
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) EXPECT_NEAR(gram[i][j], i == j ? 1.0 : 0.0, 2e-4) << i << "," << j;
}

TEST(SH, DeltaFollowsTheAdditionTheorem) {
  const glm::dvec3 d0 = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
  SH9 sh = project_delta(d0, glm::dvec3(2.0));
  for (const auto& n : test_directions()) {
    EXPECT_NEAR(irradiance(sh, n).x, band_limited_delta(2.0, glm::dot(n, d0)), 1e-5);
  }
  // Ringing: the order-2 reconstruction of a delta dips to Φ/(4π)·(−0.1583π) near 122° from it.
  const double t = -0.5333333333, expected = band_limited_delta(2.0, t);
  EXPECT_LT(expected, 0.0);
  EXPECT_NEAR(min_irradiance_luminance(sh), expected, 0.01 * std::abs(expected));
}

TEST(SH, OnePixelMapMatchesTheAnalyticClampedCosine) {
  KILN_REQUIRE_SHARED_SCENES();
  auto map = load_equirect(kiln::test::shared_scenes() / "hdri/spot1Lux.hdr");
  ASSERT_TRUE(map.ok()) << map.error().message;
  // The map's bright texels, each a direction carrying L·Ω.
  std::vector<std::pair<glm::dvec3, glm::dvec3>> deltas;
  double total = 0.0;
  for (int y = 0; y < map->height; ++y)
    for (int x = 0; x < map->width; ++x) {
      glm::dvec3 L(map->at(x, y));
      if (L.x + L.y + L.z <= 0.0) continue;
      glm::dvec3 phi = L * texel_solid_angle(*map, y);
      deltas.emplace_back(glm::dvec3(texel_direction(*map, x, y)), phi);
      total += 0.2126 * phi.x + 0.7152 * phi.y + 0.0722 * phi.z;
    }
  ASSERT_GE(deltas.size(), 1u);
  EXPECT_NEAR(total, 0.96, 0.05);  // "one non-zero pixel integrating to ~0.96"
  SH9 sh = project(*map);
  for (const auto& n : test_directions()) {
    double want = 0.0;
    for (const auto& [d, phi] : deltas) want += band_limited_delta(phi.x, glm::dot(n, d));
    EXPECT_NEAR(irradiance(sh, n).x, want, 1e-6 + 1e-6 * std::abs(want));
  }
}

TEST(Equirect, BadFilesAreBadInput) {
  auto missing = load_equirect(kiln::test::source_dir() / "tests/corpus/no_such.hdr");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::bad_input);
  auto garbage = load_equirect(kiln::test::source_dir() / "tests/corpus/bad_image_external.png");
  ASSERT_FALSE(garbage.ok());
  EXPECT_EQ(garbage.error().code, ErrorCode::bad_input);
}

}  // namespace
}  // namespace kiln::probes

namespace kiln::probes {
namespace {

TEST(SH, DeringingRemovesTheNegativeIrradianceOfADeltaSun) {
  const SH9 sun = project_delta(glm::normalize(glm::dvec3(0.3, 0.8, -0.2)), glm::dvec3(100.0));
  EXPECT_LT(min_irradiance_luminance(sun), -1.0);  // a bright small source rings below zero
  const double lambda = deringing_lambda(sun);
  EXPECT_GT(lambda, 0.0);
  const SH9 windowed = window(sun, lambda);
  EXPECT_GE(min_irradiance_luminance(windowed), -1e-4 * 100.0);
  // The least such window: a clearly weaker one still rings.
  EXPECT_LT(min_irradiance_luminance(window(sun, 0.5 * lambda)), 0.0);
  // The mean (band 0) is kept: the total incident power does not change.
  EXPECT_EQ(windowed.c[0], sun.c[0]);
}

TEST(SH, NoWindowWithoutRinging) {
  const SH9 flat = project(constant_equirect(32, 16, glm::vec3(1.0f)));
  EXPECT_EQ(deringing_lambda(flat), 0.0);
  const SH9 same = window(flat, 0.0);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(same.c[k], flat.c[k]);
}

}  // namespace
}  // namespace kiln::probes
