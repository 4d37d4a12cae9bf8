// The post passes: dilation into padding and invalid texels, and the optional denoiser.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(BakePost, DilationFillsThePaddingRingsAndInvalidTexelsFromTheirChart) {
  // An open floor under a constant sky (E = π L everywhere it sees the sky) with a closed block on it:
  // the floor texels under the block are inside geometry.
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);
  add_box(s, 0, {-0.5f, 0, -0.5f}, {0.5f, 0.5f, 0.5f}, false, 1, false);
  BakeOptions o;
  o.samples = 16;
  o.bounces = 0;
  o.sky = glm::vec3(1.0f);
  o.stitch_seams = false;
  const Baked b = baked_ok(s, 8.0f, o);
  ASSERT_EQ(b.maps.pages.size(), 1u);
  const Page& page = b.maps.pages[0];
  std::size_t invalid = 0, dilated = 0, empty = 0;
  for (std::size_t i = 0; i < page.state.size(); ++i) {
    const int x = int(i % page.width), y = int(i / page.width);
    switch (page.state[i]) {
      case TexelState::invalid:
        ++invalid;
        // Under the block, dilation brings the values of the floor's valid texels around: lit, never NaN.
        EXPECT_TRUE(std::isfinite(page.irradiance[i].g));
        EXPECT_EQ(page.chart[i], b.atlas.atlas.meshes[0].chart[0]);
        break;
      case TexelState::dilated: {
        ++dilated;
        EXPECT_GT(page.irradiance[i].g, 0.0f) << x << ", " << y;
        // Within `padding` texels of a covered texel.
        bool near = false;
        for (int dy = -2; dy <= 2 && !near; ++dy)
          for (int dx = -2; dx <= 2 && !near; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= page.width || ny >= page.height) continue;
            const auto st = page.state[std::size_t(ny) * page.width + nx];
            near = st == TexelState::valid || st == TexelState::invalid;
          }
        EXPECT_TRUE(near) << "dilated beyond the padding at " << x << ", " << y;
        break;
      }
      case TexelState::empty:
        ++empty;
        EXPECT_EQ(page.irradiance[i], glm::vec3(0.0f));
        break;
      case TexelState::valid: break;
    }
  }
  EXPECT_GT(invalid, 20u);  // the 1 m² under the block at 8 texels/m, less its border
  EXPECT_GT(dilated, 100u);
  // The floor texels right beside the block see half a sky at most; the texels under it were filled
  // from those neighbours, so none is brighter than the open floor (π).
  for (std::size_t i = 0; i < page.state.size(); ++i)
    if (page.state[i] == TexelState::invalid) {
      EXPECT_LE(page.irradiance[i].g, kPi * 1.001);
    }
}

TEST(BakePost, DenoiserLowersTheIndirectNoiseWithoutShiftingIt) {
  // A room lit by a small panel: the indirect light is smooth but noisy at 16 samples.
  scene::Scene s;
  add_material(s, glm::vec3(0.7f));
  const int lamp = add_material(s, glm::vec3(0.0f), glm::vec3(20.0f));
  add_box(s, 0, {-1, 0, -1}, {1, 2, 1}, true, 2);
  add_quad(s, lamp, {-0.2f, 1.99f, -0.2f}, {0.4f, 0, 0}, {0, 0, 0.4f}, 1, false);
  auto bake = [&](bool denoise, std::uint32_t seed) {
    BakeOptions o;
    o.samples = 16;
    o.bounces = 2;
    o.seed = seed;
    o.denoise = denoise;
    o.stitch_seams = false;
    return baked_ok(s, 10.0f, o);
  };
  auto indirect_stats = [](const Baked& a, const Baked& b, double& sigma, double& mean) {
    double sum2 = 0, sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.maps.pages[0].state.size(); ++i) {
      if (a.maps.pages[0].state[i] != TexelState::valid) continue;
      const double d = a.maps.pages[0].indirect[i].g - b.maps.pages[0].indirect[i].g;
      sum2 += d * d;
      sum += a.maps.pages[0].indirect[i].g;
      ++n;
    }
    sigma = std::sqrt(sum2 / (2.0 * n));
    mean = sum / n;
  };
  double raw_sigma, raw_mean, den_sigma, den_mean;
  indirect_stats(bake(false, 1), bake(false, 2), raw_sigma, raw_mean);
  indirect_stats(bake(true, 1), bake(true, 2), den_sigma, den_mean);
  EXPECT_LT(den_sigma, 0.5 * raw_sigma) << "raw " << raw_sigma << " denoised " << den_sigma;
  EXPECT_NEAR(den_mean, raw_mean, 0.03 * raw_mean);
}

// A room open on one side to a sky and a sun: each gather ray either leaves through the opening (sky) or
// hits a wall (bounce light), so the two estimates' noise cancels in E. The denoiser filters them together.
scene::Scene room_open_to_the_sky() {
  scene::Scene s;
  add_material(s, glm::vec3(0.7f));
  const glm::vec3 lo(-1, 0, -1), X(2, 0, 0), Y(0, 2, 0), Z(0, 0, 2);
  add_quad(s, 0, lo, Z, X, 2);      // floor, facing +y
  add_quad(s, 0, lo + Y, X, Z, 2);  // ceiling, facing -y
  add_quad(s, 0, lo, X, Y, 2);      // back wall (z = -1), facing +z
  add_quad(s, 0, lo, Y, Z, 2);      // x = -1, facing +x
  add_quad(s, 0, lo + X, Z, Y, 2);  // x = +1, facing -x
  scene::Light sun;                      // the open side is z = +1
  sun.type = scene::LightType::directional;
  sun.intensity = 5.0f;
  sun.direction = glm::normalize(glm::vec3(0.3f, -0.8f, -1.0f));
  s.lights.push_back(sun);
  return s;
}

BakeOptions open_room_options(int samples, bool denoise) {
  BakeOptions o;
  o.samples = samples;
  o.min_samples = std::min(samples, 16);
  if (samples > 256) o.min_samples = samples;  // a converged reference
  o.sky = glm::vec3(0.6f, 0.7f, 1.0f);
  o.denoise = denoise;
  o.stitch_seams = false;
  o.dilate = false;
  return o;
}

TEST(BakePost, DenoiserLowersTheErrorOfARoomOpenToTheSky) {
  const scene::Scene s = room_open_to_the_sky();
  const Baked reference = baked_ok(s, 10.0f, open_room_options(2048, false));
  auto rms_error = [&](const Baked& b) {
    double sum2 = 0;
    std::size_t n = 0;
    const Page& ref = reference.maps.pages[0];
    for (std::size_t i = 0; i < ref.state.size(); ++i) {
      if (ref.state[i] != TexelState::valid || b.maps.pages[0].state[i] != TexelState::valid) continue;
      const double e = ref.irradiance[i].g;
      const double d = (b.maps.pages[0].irradiance[i].g - e) / e;
      sum2 += d * d;
      ++n;
    }
    return std::sqrt(sum2 / double(std::max<std::size_t>(1, n)));
  };
  const double raw = rms_error(baked_ok(s, 10.0f, open_room_options(32, false)));
  const double denoised = rms_error(baked_ok(s, 10.0f, open_room_options(32, true)));
  std::printf("relative RMS error of E: raw %.4f, denoised %.4f\n", raw, denoised);
  EXPECT_LT(denoised, 0.7 * raw);
}

TEST(BakePost, DenoiserKeepsTheSunsShadows) {
  // The sun's light is traced exactly (a delta light: no noise): the denoiser leaves it as it is, texel
  // by texel, and moves only the sky's and the bounce light.
  const scene::Scene s = room_open_to_the_sky();
  const Baked raw = baked_ok(s, 10.0f, open_room_options(32, false));
  const Baked den = baked_ok(s, 10.0f, open_room_options(32, true));
  const Page &a = raw.maps.pages[0], &b = den.maps.pages[0];
  ASSERT_EQ(a.sky.size(), a.direct.size());
  std::size_t lit = 0;
  for (std::size_t i = 0; i < a.state.size(); ++i) {
    if (a.state[i] != TexelState::valid) continue;
    const glm::vec3 sun_a = a.direct[i] - a.sky[i], sun_b = b.direct[i] - b.sky[i];
    lit += sun_a.g > 0.1f;
    EXPECT_NEAR(sun_a.g, sun_b.g, 1e-4f * (1.0f + sun_a.g)) << "texel " << i;
  }
  EXPECT_GT(lit, 50u);  // the sun reaches the floor and a wall
}

}  // namespace
}  // namespace kiln::bake::test
