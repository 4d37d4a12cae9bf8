// Pre-convolved specular levels: a constant map stays constant at every level, and each level matches a
// brute-force GGX convolution over every source texel at sample directions.
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/environment.h"
#include "kiln/probes/specular.h"
#include "test_util.h"

namespace kiln::probes {
namespace {

TEST(Specular, ConstantMapGivesTheSameRadianceAtEveryLevel) {
  const CubeMap cube = make_cube(32, glm::vec3(1.0f, 2.0f, 3.0f));
  SpecularOptions o;
  o.samples = 256;
  const auto levels = prefilter_specular(cube, o);
  ASSERT_EQ(int(levels.size()), default_specular_levels(32));
  for (std::size_t k = 0; k < levels.size(); ++k) {
    EXPECT_EQ(levels[k].size, std::max(1, 32 >> k));
    for (int f = 0; f < 6; ++f)
      for (const auto& v : levels[k].faces[f]) {
        ASSERT_NEAR(v.r, 1.0f, 1e-4f) << "level " << k;
        ASSERT_NEAR(v.b, 3.0f, 3e-4f) << "level " << k;
      }
  }
}

// A sky gradient with a sun 40 times brighter than the sky, over a few texels.
CubeMap test_sky(int size) {
  EquirectMap map;
  map.width = 128;
  map.height = 64;
  map.radiance.resize(128 * 64);
  const glm::vec3 sun_dir = glm::normalize(glm::vec3(0.4f, 0.6f, -0.5f));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x) {
      const glm::vec3 d = texel_direction(map, x, y);
      glm::vec3 c = d.y > 0 ? glm::vec3(0.3f, 0.5f, 1.0f) * (0.5f + d.y) : glm::vec3(0.2f, 0.15f, 0.1f);
      if (glm::dot(d, sun_dir) > 0.995f) c += glm::vec3(40.0f);
      map.radiance[y * 128 + x] = c;
    }
  return equirect_to_cube(map, size);
}

TEST(Specular, LevelsMatchABruteForceConvolution) {
  const CubeMap cube = test_sky(32);
  SpecularOptions o;
  o.samples = 1024;
  const auto levels = prefilter_specular(cube, o);
  const int K = int(levels.size());
  const glm::vec3 dirs[] = {{0, 1, 0},           {0.4f, 0.6f, -0.5f},  {1, 0, 0}, {-0.3f, 0.2f, 0.9f}, {0.1f, -1, 0.2f},
                            {0.5f, 0.7f, -0.3f}, {-0.7f, -0.1f, -0.7f}};
  for (int k = 1; k < K; ++k) {
    const double roughness = double(k) / (K - 1);
    for (const glm::vec3& raw : dirs) {
      const glm::vec3 d = glm::normalize(raw);
      const glm::dvec3 expected = specular_brute_force(cube, glm::dvec3(d), roughness);
      const glm::vec3 got = sample_mips({levels[k]}, d, 0.0f);
      // Within 5% of the brute force, plus 2% of the sky's brightness for the texel interpolation.
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], expected[c], 0.05 * expected[c] + 0.02)
            << "level " << k << " (roughness " << roughness << ") direction " << d.x << "," << d.y << "," << d.z;
    }
  }
}

// A sky of 1 with one texel of 20000 (a small sun): sampling the GGX lobe alone blurs it over the mip its
// samples read, so every level is summed exactly over the bright texels besides the lobe's samples. Each
// level's mean error against the brute force, over all its texels, stays under 1.5%.
TEST(Specular, ASmallBrightSunIsSummedExactlyAtEveryLevel) {
  CubeMap cube = make_cube(32, glm::vec3(1.0f));
  cube.at(2, 11, 20) = glm::vec3(20000.0f);  // on +Y, off-centre
  SpecularOptions o;
  o.levels = 5;
  const auto levels = prefilter_specular(cube, o);
  for (int k = 1; k < 5; ++k) {
    const double roughness = k / 4.0;
    double error = 0.0, mean = 0.0;
    for (int f = 0; f < 6; ++f)
      for (int y = 0; y < levels[k].size; ++y)
        for (int x = 0; x < levels[k].size; ++x) {
          const glm::vec3 d = texel_direction(levels[k], f, x, y);
          const double want = specular_brute_force(cube, glm::dvec3(d), roughness).g;
          error += std::fabs(double(levels[k].at(f, x, y).g) - want);
          mean += want;
        }
    EXPECT_LT(error / mean, 0.015) << "level " << k << " (roughness " << roughness << ")";
  }
}

TEST(Specular, FilteredImportanceSamplingNeedsFewerSamples) {
  // At 32 samples, reading the source mip that matches each sample's footprint is much closer to the
  // converged result than reading the full-resolution source (the sun turns into a few bright spots).
  const CubeMap cube = test_sky(64);
  SpecularOptions few, plain;
  few.samples = plain.samples = 32;
  plain.filtered = false;
  SpecularOptions many;
  many.samples = 4096;
  const auto a = prefilter_specular(cube, few), b = prefilter_specular(cube, plain),
             ref = prefilter_specular(cube, many);
  const int k = 2;
  double err_fis = 0, err_plain = 0;
  for (int f = 0; f < 6; ++f)
    for (std::size_t i = 0; i < ref[k].faces[f].size(); ++i) {
      err_fis += std::pow(double(a[k].faces[f][i].g - ref[k].faces[f][i].g), 2);
      err_plain += std::pow(double(b[k].faces[f][i].g - ref[k].faces[f][i].g), 2);
    }
  EXPECT_LT(err_fis, 0.25 * err_plain) << "FIS " << std::sqrt(err_fis) << " plain " << std::sqrt(err_plain);
}

}  // namespace
}  // namespace kiln::probes
