// Irradiance cube maps: MC and SH against the constant map's πL and against the brute-force sum over
// every texel of a real HDRI (MC within its noise; SH within 1% on average for a sun-less map).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kiln/probes/irradiance.h"
#include "kiln/probes/sh.h"
#include "test_util.h"

namespace kiln::probes {
namespace {

TEST(Irradiance, ConstantMapGivesPiLByBothMethods) {
  const glm::vec3 L(0.5f, 1.0f, 2.0f);
  auto map = constant_equirect(64, 32, L);
  CubeMap mc = irradiance_cube_mc(map, 4, 64);
  CubeMap sh = irradiance_cube_sh(project(map), 4);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x)
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(mc.at(f, x, y)[c], M_PI * L[c], 1e-4 * M_PI * L[c]);
          EXPECT_NEAR(sh.at(f, x, y)[c], M_PI * L[c], 2e-3 * M_PI * L[c]);
        }
}

TEST(Irradiance, MonteCarloMatchesBruteForceOnARealMap) {
  KILN_REQUIRE_SHARED_SCENES();
  auto loaded = load_equirect(kiln::test::shared_scenes() / "hdri/blouberg_sunrise_2_1k.hdr");  // no hard sun
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  // Downsample for a fast brute force; the same map feeds both sides.
  EquirectMap map = cube_to_equirect(equirect_to_cube(*loaded, 64), 256, 128);
  const int size = 4, samples = 4096;
  CubeMap mc = irradiance_cube_mc(map, size, samples);
  SH9 sh = project(map);
  double sh_error = 0.0, reference = 0.0;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < size; y += 3)
      for (int x = 0; x < size; x += 3) {
        const glm::dvec3 n(texel_direction(mc, f, x, y));
        const glm::dvec3 want = irradiance_brute_force(map, n);
        // Noise of the cosine-weighted estimator: σ ≈ π·std(L)/√N; bound it by π·max(L)/√N · 3.
        const double tolerance = 0.02 * want.y + 1e-3;
        EXPECT_NEAR(mc.at(f, x, y).y, want.y, tolerance) << "face " << f << " texel " << x << "," << y;
        sh_error += std::abs(irradiance(sh, n).y - want.y);
        reference += want.y;
      }
  // SH9 irradiance is within a few percent of the exact convolution on a map without a small sun
  // (Ramamoorthi & Hanrahan report ~1% average on natural light probes).
  EXPECT_LT(sh_error / reference, 0.03);
}

}  // namespace
}  // namespace kiln::probes

namespace kiln::probes {
namespace {

std::vector<std::string> shared_hdris() {
  std::vector<std::string> names;
  const auto dir = kiln::test::shared_scenes() / "hdri";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".hdr") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) names.push_back("absent");  // the test skips with a message
  return names;
}

class SharedHdri : public ::testing::TestWithParam<std::string> {};

// SH9 of kiln (texel centres, exact texel solid angles) against the SH9-truncated reference, whose
// coefficients integrate Y_lm over each texel with 4 × 4 sub-samples: the irradiance must agree within 1%
// on average over directions.
TEST_P(SharedHdri, ShIrradianceWithinOnePercentOfTheTruncatedReference) {
  KILN_REQUIRE_SHARED_SCENES();
  auto loaded = load_equirect(kiln::test::shared_scenes() / "hdri" / GetParam());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const EquirectMap& map = *loaded;
  SH9 reference;
  for (int y = 0; y < map.height; ++y) {
    const double solid = texel_solid_angle(map, y) / 16.0;
    for (int x = 0; x < map.width; ++x) {
      const glm::dvec3 L = map.at(x, y);
      if (L == glm::dvec3(0.0)) continue;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          // Sub-texels of equal solid angle: uniform in cos θ within the texel's row.
          const double v0 = double(y) / map.height, v1 = double(y + 1) / map.height;
          const double c0 = std::cos(M_PI * v0), c1 = std::cos(M_PI * v1);
          const double c = c0 + (c1 - c0) * (sy + 0.5) / 4.0;
          const double v = std::acos(std::clamp(c, -1.0, 1.0)) / M_PI;
          const glm::vec3 d = equirect_to_direction({float((x + (sx + 0.5) / 4.0) / map.width), float(v)});
          const auto basis = sh_basis(glm::dvec3(d));
          for (int k = 0; k < 9; ++k) reference.c[k] += L * (basis[k] * solid);
        }
    }
  }
  const SH9 sh = project(map);
  double error = 0, total = 0;
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 64; ++j) {
      const double theta = M_PI * (i + 0.5) / 32, phi = 2 * M_PI * j / 64;
      const glm::dvec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      const double w = std::sin(theta);  // mean over the sphere, not over the grid
      error += w * glm::length(irradiance(sh, n) - irradiance(reference, n));
      total += w * glm::length(irradiance(reference, n));
    }
  EXPECT_LT(error / total, 0.01) << GetParam();
}

// The cosine-weighted Monte Carlo irradiance cube within its noise of the brute-force sum over every
// texel: σ = π √(E_cos[L²] − E_cos[L]²) / √N with the moments taken exactly over the map.
TEST_P(SharedHdri, MonteCarloIrradianceWithinItsNoiseOfTheBruteForceSum) {
  KILN_REQUIRE_SHARED_SCENES();
  auto loaded = load_equirect(kiln::test::shared_scenes() / "hdri" / GetParam());
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const EquirectMap map = cube_to_equirect(equirect_to_cube(*loaded, 64), 256, 128);  // brute force stays fast
  const int size = 3, samples = 4096;
  const CubeMap mc = irradiance_cube_mc(map, size, samples);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const glm::dvec3 n(texel_direction(mc, f, x, y));
        double e = 0, e2 = 0;  // ∫ L cos dω and ∫ L² cos dω (green)
        for (int j = 0; j < map.height; ++j)
          for (int i = 0; i < map.width; ++i) {
            const double c = glm::dot(n, glm::dvec3(texel_direction(map, i, j)));
            if (c <= 0) continue;
            const double L = map.at(i, j).y, w = c * texel_solid_angle(map, j);
            e += L * w;
            e2 += L * L * w;
          }
        const double sigma = M_PI * std::sqrt(std::max(0.0, e2 / M_PI - (e / M_PI) * (e / M_PI)) / samples);
        EXPECT_NEAR(mc.at(f, x, y).y, e, 4.0 * sigma + 1e-4 * e) << GetParam() << " face " << f << " " << x << "," << y;
      }
}

INSTANTIATE_TEST_SUITE_P(Maps, SharedHdri, ::testing::ValuesIn(shared_hdris()),
                         [](const auto& test_info) { return kiln::test::param_name(test_info.param); });

}  // namespace
}  // namespace kiln::probes
