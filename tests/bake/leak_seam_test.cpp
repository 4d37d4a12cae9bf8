// Leaks, seams and determinism: a floor that runs under a wall into sunlight, 1 cm walls, the seam of a
// lit cylinder, and the same lightmaps from 1 thread or 2.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

// A dark room (x < −t/2) closed on every side, whose floor runs on under the wall (thickness t) into a
// sunlit exterior with a sky. Nothing lights the inside: every interior texel must be exactly 0.
scene::Scene room_beside_sunlight(float t) {
  scene::Scene s;
  add_material(s, glm::vec3(0.8f));
  add_quad(s, 0, {-4, 0, -2}, {0, 0, 4}, {8, 0, 0}, 8);           // the floor, both sides, facing up
  add_box(s, 0, {-t / 2, 0, -2.2f}, {t / 2, 2.5f, 2.2f}, false);  // the wall the floor runs under
  add_box(s, 0, {-4.2f, 0, -2.2f}, {-4.0f, 2.5f, 2.2f}, false);   // far wall
  add_box(s, 0, {-4.2f, 0, -2.2f}, {t / 2, 2.5f, -2.0f}, false);  // side walls
  add_box(s, 0, {-4.2f, 0, 2.0f}, {t / 2, 2.5f, 2.2f}, false);
  add_box(s, 0, {-4.2f, 2.5f, -2.2f}, {t / 2, 2.7f, 2.2f}, false);             // ceiling
  add_box(s, 0, {-4.2f, -0.2f, -2.2f}, {t / 2, 0.0f, 2.2f}, false, 1, false);  // ground under the room
  scene::Light sun;
  sun.type = scene::LightType::directional;
  sun.intensity = 5.0f;
  sun.direction = glm::normalize(glm::vec3(-1.0f, -1.0f, 0.2f));  // slanting towards the wall
  s.lights.push_back(sun);
  return s;
}

void check_no_leak(float thickness, float texels_per_metre) {
  const scene::Scene s = room_beside_sunlight(thickness);
  BakeOptions o;
  o.samples = 64;
  o.bounces = 2;
  o.sky = glm::vec3(0.3f);
  const Baked b = baked_ok(s, texels_per_metre, o);
  std::size_t interior = 0, lit_exterior = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i];
    const bool inside = p.x <= -thickness / 2 + 1e-4f && p.x >= -4.0f - 1e-4f && std::fabs(p.z) <= 2.0f + 1e-4f &&
                        p.y >= -1e-4f && p.y <= 2.5f + 1e-4f;
    if (inside) {
      ++interior;
      EXPECT_EQ(page.irradiance[i], glm::vec3(0.0f)) << "light leaked to " << p.x << ", " << p.y << ", " << p.z;
    } else if (p.y == 0.0f && p.x > thickness / 2 + 0.5f && page.irradiance[i].g > 1.0f) {
      ++lit_exterior;
    }
  });
  EXPECT_GT(interior, 1000u);                  // the test looks at the room…
  EXPECT_GT(lit_exterior, 500u);               // …and the sun does shine outside
  EXPECT_GT(b.maps.stats.invalid_texels, 0u);  // the floor texels under the wall
}

TEST(BakeLeaks, FloorUnderAWallIntoSunlight) { check_no_leak(0.2f, 16.0f); }
TEST(BakeLeaks, OneCentimetreWall) { check_no_leak(0.01f, 16.0f); }

// Bilinear lookup of E on the texels that hold a value (as a renderer would read the dilated page).
glm::vec3 bilinear(const Page& page, glm::vec2 uv) {
  const float x = uv.x * page.width - 0.5f, y = uv.y * page.height - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  glm::vec3 sum(0.0f);
  float w = 0;
  for (int k = 0; k < 4; ++k) {
    const int xi = std::clamp(x0 + (k & 1), 0, page.width - 1), yi = std::clamp(y0 + (k >> 1), 0, page.height - 1);
    const float wk = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
    const std::size_t i = std::size_t(yi) * page.width + xi;
    if (page.state[i] == TexelState::empty || page.state[i] == TexelState::invalid) continue;
    sum += wk * page.irradiance[i];
    w += wk;
  }
  return w > 0 ? sum / w : sum;
}

struct SeamStats {
  double rms = 0;
  std::size_t points = 0;
};

// Along every seam edge (one edge in 3-D, two in UV), the two sides' lookups.
SeamStats seam_differences(const Baked& b) {
  const auto& mesh = b.atlas.atlas.meshes[0];
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<glm::vec2, glm::vec2>>> edges;
  for (std::size_t t = 0; t < mesh.indices.size() / 3; ++t)
    for (int e = 0; e < 3; ++e) {
      std::uint32_t a = mesh.indices[3 * t + e], c = mesh.indices[3 * t + (e + 1) % 3];
      std::uint32_t ra = mesh.vertex_ref[a], rc = mesh.vertex_ref[c];
      glm::vec2 ua = mesh.uv[a], uc = mesh.uv[c];
      if (ra > rc) std::swap(ra, rc), std::swap(ua, uc);
      edges[{ra, rc}].push_back({ua, uc});
    }
  SeamStats st;
  double sum2 = 0;
  const Page& page = b.maps.pages[0];
  for (const auto& [key, sides] : edges) {
    if (sides.size() != 2 ||
        glm::length(sides[0].first - sides[1].first) + glm::length(sides[0].second - sides[1].second) < 1e-6f)
      continue;
    for (float t : {0.25f, 0.5f, 0.75f}) {
      const glm::vec3 a = bilinear(page, glm::mix(sides[0].first, sides[0].second, t));
      const glm::vec3 c = bilinear(page, glm::mix(sides[1].first, sides[1].second, t));
      sum2 += double(a.g - c.g) * double(a.g - c.g);
      ++st.points;
    }
  }
  st.rms = st.points ? std::sqrt(sum2 / st.points) : 0.0;
  return st;
}

TEST(BakeSeams, AcrossTheSeamOfALitCylinderTexelsAgreeWithinTheNoise) {
  scene::Scene s;
  add_material(s, glm::vec3(0.6f));
  add_cylinder(s, 0, 48, 0.5f, 1.0f);
  scene::Light light;
  light.type = scene::LightType::point;
  light.intensity = 4.0f;
  light.position = {1.5f, 0.8f, 0.7f};
  s.lights.push_back(light);
  BakeOptions o;
  o.samples = 64;
  o.sky = glm::vec3(0.5f);
  auto bake_with = [&](bool stitch, std::uint32_t seed) {
    BakeOptions oo = o;
    oo.stitch_seams = stitch;
    oo.seed = seed;
    return baked_ok(s, 32.0f, oo);
  };
  const Baked stitched = bake_with(true, 1), raw = bake_with(false, 1), other_seed = bake_with(false, 2);
  const double sigma = noise_sigma(raw, other_seed);  // the texel noise, from two seeds
  const SeamStats before = seam_differences(raw), after = seam_differences(stitched);
  ASSERT_GT(after.points, 20u) << "the cylinder has a seam";
  EXPECT_LE(after.rms, sigma) << "before stitching " << before.rms << ", noise " << sigma;
  EXPECT_LT(after.rms, before.rms);
}

TEST(BakeDeterminism, OneThreadOrTwoGiveTheSameLightmaps) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f), glm::vec3(0.0f));
  int lamp = add_material(s, glm::vec3(0.0f), glm::vec3(4.0f));
  add_box(s, 0, {-1, 0, -1}, {1, 2, 1}, true, 2);
  add_quad(s, lamp, {-0.25f, 1.99f, -0.25f}, {0.5f, 0, 0}, {0, 0, 0.5f}, 1, false);  // facing down
  BakeOptions o;
  o.samples = 32;
  o.bounces = 3;
  o.ao_distance = 0.5f;
  o.seed = 7;
  o.threads = 1;
  const Baked one = baked_ok(s, 10.0f, o);
  o.threads = 2;
  const Baked two = baked_ok(s, 10.0f, o);
  ASSERT_EQ(one.maps.pages.size(), two.maps.pages.size());
  for (std::size_t p = 0; p < one.maps.pages.size(); ++p) {
    const Page &a = one.maps.pages[p], &b = two.maps.pages[p];
    ASSERT_EQ(a.irradiance.size(), b.irradiance.size());
    EXPECT_EQ(0, std::memcmp(a.irradiance.data(), b.irradiance.data(), a.irradiance.size() * sizeof(glm::vec3)));
    EXPECT_EQ(0, std::memcmp(a.ao.data(), b.ao.data(), a.ao.size() * sizeof(float)));
  }
  double lit = 0;
  for_valid_texels(one.maps, [&](const Page& page, std::size_t i) { lit += page.irradiance[i].g; });
  EXPECT_GT(lit, 0.0);
}

}  // namespace
}  // namespace kiln::bake::test
