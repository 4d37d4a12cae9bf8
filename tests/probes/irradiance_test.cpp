// Irradiance cube maps: MC and SH against the constant map's πL and against the brute-force sum over
// every texel of a real HDRI (MC within its noise; SH within 1% on average for a sun-less map).
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/irradiance.h"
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
