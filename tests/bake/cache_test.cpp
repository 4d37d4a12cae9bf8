// The lightmap cache (BakeOptions::indirect == cache): --bounces auto in the furnace, agreement with the
// path tracer, adaptive sampling, and walls that a chart runs under.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

constexpr double kPi = std::numbers::pi;

// A closed room of albedo 0.5 whose walls emit 1: E = π Σ 0.5^k = 2π.
TEST(BakeCache, FurnaceWithAutoBouncesIsTwoPiWithinTheNoiseTarget) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f), glm::vec3(1.0f));
  add_box(s, 0, {-1, -1, -1}, {1, 1, 1}, /*inward=*/true, 2);
  BakeOptions o;  // the defaults: cache, auto bounces, 2% noise target
  o.stitch_seams = false;
  const Baked b = baked_ok(s, 6.0f, o);
  double sum = 0.0;
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    EXPECT_NEAR(page.irradiance[i].g, 2.0 * kPi, 3.0 * o.noise * 2.0 * kPi) << "texel " << i;
    sum += page.irradiance[i].g;
    ++n;
  });
  ASSERT_GT(n, 500u);
  EXPECT_NEAR(sum / double(n), 2.0 * kPi, 0.01 * 2.0 * kPi);
  // Bounce pass k adds 0.5^k / 2 of E: under 2% from k = 5 on; the rest of the series is extrapolated
  // into the cache, then the final pass.
  EXPECT_GE(b.maps.stats.passes, 5);
  EXPECT_LE(b.maps.stats.passes, 8);
}

// A room lit by a small ceiling panel: mostly indirect light, on every wall.
scene::Scene lit_room() {
  scene::Scene s;
  add_material(s, glm::vec3(0.7f));
  const int lamp = add_material(s, glm::vec3(0.0f), glm::vec3(20.0f));
  const int red = add_material(s, glm::vec3(0.7f, 0.1f, 0.1f));
  add_box(s, 0, {-1, 0, -1}, {1, 2, 1}, true, 2);
  add_box(s, red, {-0.4f, 0, -0.4f}, {0.2f, 0.8f, 0.2f}, false, 1);
  add_quad(s, lamp, {-0.2f, 1.99f, -0.2f}, {0.4f, 0, 0}, {0, 0, 0.4f}, 1, false);
  return s;
}

TEST(BakeCache, AgreesWithThePathTracerInALitRoom) {
  const scene::Scene s = lit_room();
  BakeOptions path;
  path.indirect = Indirect::path;
  path.samples = 2048;
  path.bounces = 16;
  path.stitch_seams = false;
  BakeOptions cache;
  cache.samples = 256;
  cache.noise = 0.01f;
  cache.stitch_seams = false;
  const Baked p = baked_ok(s, 8.0f, path), c = baked_ok(s, 8.0f, cache);
  ASSERT_EQ(p.maps.pages.size(), c.maps.pages.size());
  double sum_p = 0.0, sum_c = 0.0;
  std::vector<double> rel;
  for (std::size_t pg = 0; pg < p.maps.pages.size(); ++pg) {
    const Page &a = p.maps.pages[pg], &b = c.maps.pages[pg];
    for (std::size_t i = 0; i < a.state.size(); ++i) {
      if (a.state[i] != TexelState::valid || b.state[i] != TexelState::valid || !(a.irradiance[i].g > 0.0f)) continue;
      sum_p += a.irradiance[i].g;
      sum_c += b.irradiance[i].g;
      rel.push_back(std::fabs(b.irradiance[i].g / a.irradiance[i].g - 1.0));
    }
  }
  ASSERT_GT(rel.size(), 500u);
  std::sort(rel.begin(), rel.end());
  EXPECT_NEAR(sum_c / sum_p, 1.0, 0.02);             // the cache's bias: under 2%
  EXPECT_LT(rel[rel.size() / 2], 0.06) << "median";  // and texel by texel within the noise of both
  EXPECT_GT(c.maps.stats.passes, 3);
  EXPECT_LT(c.maps.stats.rays, p.maps.stats.rays / 4);
}

// An open plane under a sky and a soft sun, with a block: texels far from the block see everything and
// stop at min_samples; texels in the block's penumbra have noisy sun visibility and sample more.
TEST(BakeCache, AdaptiveSamplingStopsEarlyInTheOpenAndSamplesMoreInAPenumbra) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-4, 0, -4}, {0, 0, 8}, {8, 0, 0}, 8);
  add_box(s, 0, {-0.5f, 0, -0.5f}, {0.5f, 2.0f, 0.5f}, false, 2);
  scene::Light sun;
  sun.type = scene::LightType::directional;
  sun.intensity = 5.0f;
  sun.direction = glm::normalize(glm::vec3(1.0f, -1.0f, 0.0f));
  s.lights.push_back(sun);
  BakeOptions o;
  o.sky = glm::vec3(0.3f);
  o.sun_angle_degrees = 10.0f;
  o.samples = 256;
  o.stitch_seams = false;
  const Baked b = baked_ok(s, 8.0f, o);
  double open = 0.0, penumbra = 0.0;
  std::size_t n_open = 0, n_penumbra = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i];
    if (std::fabs(p.y) > 1e-4f) return;  // the plane only
    const float d = std::max(std::fabs(p.x), std::fabs(p.z));
    if (d > 3.0f) open += page.samples[i], ++n_open;
    // The shadow falls towards +x; its edge 2 m behind the block is blurred by the 10° sun.
    if (p.x > 1.5f && p.x < 2.5f && std::fabs(p.z) < 0.3f) penumbra += page.samples[i], ++n_penumbra;
  });
  ASSERT_GT(n_open, 50u);
  ASSERT_GT(n_penumbra, 10u);
  open /= double(n_open);
  penumbra /= double(n_penumbra);
  EXPECT_LT(open, 0.5 * 256.0 * 2.0) << "open texels should stop well before the limit";
  EXPECT_GT(penumbra, 1.5 * open) << "open " << open << " penumbra " << penumbra;
  EXPECT_LT(b.maps.stats.noise.median, 0.05);
}

// A floor of planks 2 cm wide with 1 cm gaps (each its own chart, a fifth of a texel at 10 texels/m) under
// a sky, and strips of it under a wall: no covered texel is darker than half its 3-D neighbourhood's mean
// (thin charts get points on their surface; an invalid texel with no valid texel in its chart takes the
// nearest valid value in 3-D, never black).
// Covered floor texels (y = 0) darker than half the mean of the covered floor texels within 0.3 m of
// them (a dilated invalid texel that took a value from inside geometry, or none, would be).
std::size_t dark_floor_texels(const Baked& b, std::size_t& covered_count) {
  struct Texel {
    glm::vec3 position;
    float e;
  };
  std::vector<Texel> covered;
  for (const Page& page : b.maps.pages)
    for (std::size_t i = 0; i < page.state.size(); ++i)
      if ((page.state[i] == TexelState::valid || page.state[i] == TexelState::invalid) &&
          std::fabs(page.position[i].y) < 1e-4f)
        covered.push_back({page.position[i], page.irradiance[i].g});
  covered_count = covered.size();
  std::size_t dark = 0;
  for (const Texel& t : covered) {
    double sum = 0.0;
    int n = 0;
    for (const Texel& u : covered)
      if (glm::length(u.position - t.position) < 0.3f) sum += u.e, ++n;
    if (t.e < 0.5 * sum / n) ++dark;
  }
  return dark;
}

// The scene under a uniform sky at 10 texels/m: more than `min_covered` floor texels, none dark.
void expect_no_dark_floor_texels(const scene::Scene& s, std::size_t min_covered) {
  BakeOptions o;
  o.sky = glm::vec3(0.5f);
  o.stitch_seams = false;
  const Baked b = baked_ok(s, 10.0f, o);
  std::size_t covered = 0;
  EXPECT_EQ(dark_floor_texels(b, covered), 0u) << "of " << covered;
  EXPECT_GT(covered, min_covered);
}

TEST(BakeCache, ThinStripsGetNoDarkTexels) {
  scene::Scene s;
  add_material(s, glm::vec3(0.6f));
  for (int k = 0; k < 60; ++k) add_quad(s, 0, {-0.9f + 0.03f * float(k), 0, -1}, {0, 0, 2}, {0.02f, 0, 0});
  add_box(s, 0, {-0.2f, 0, -0.3f}, {0.2f, 1.0f, 0.3f}, false);  // a block standing on some planks
  expect_no_dark_floor_texels(s, 100);
}

// A 1 cm wall (a closed single-sided box) standing on one floor quad that runs on under it, open to the sky
// on both sides: the floor texels the wall crosses keep the side of their central point, and none is dark.
TEST(BakeCache, FloorUnderAWallGetsNoDarkTexels) {
  scene::Scene s;
  add_material(s, glm::vec3(0.6f));
  add_quad(s, 0, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0});
  add_box(s, 0, {-0.005f, 0, -0.8f}, {0.005f, 1.0f, 0.8f}, false);
  expect_no_dark_floor_texels(s, 300);
}

}  // namespace
}  // namespace kiln::bake::test
