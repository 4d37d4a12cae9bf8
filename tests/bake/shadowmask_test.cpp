// Mixed lights (MixedLight, Page::shadowmask): E without the light's direct light, plus the light added
// back unshadowed × the shadowmask, gives the full bake; channels go to lights by overlap.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

const glm::vec3 kSunTravel = glm::normalize(glm::vec3(-0.5f, -1.0f, -0.3f));
constexpr float kSunE = 6.0f;

// A 4 m floor with a 1 m box on it, both light grey (their bounces matter), under a sky and a sun.
scene::Scene floor_and_box() {
  scene::Scene s;
  add_material(s, glm::vec3(0.8f));
  add_quad(s, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);
  add_box(s, 0, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, false);
  return s;
}

BakeOptions sunlit(bool mixed) {
  BakeOptions o;
  o.sky = glm::vec3(0.2f, 0.25f, 0.3f);
  scene::Light sun;
  sun.name = "sun";
  sun.type = scene::LightType::directional;
  sun.direction = kSunTravel;
  sun.intensity = kSunE;
  o.punctual_lights.push_back(sun);
  o.sun_angle_degrees = 5.0f;  // a wide penumbra, so the shadowmask's softness is measured too
  o.samples = 128;
  if (mixed) o.mixed_lights = {"sun"};
  return o;
}

float lum(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

TEST(Shadowmask, LightmapPlusTheMixedSunThroughTheMaskIsTheFullBake) {
  const scene::Scene s = floor_and_box();
  const Baked full = baked_ok(s, 12.0f, sunlit(false));
  const Baked mixed = baked_ok(s, 12.0f, sunlit(true));
  ASSERT_EQ(mixed.maps.mixed.size(), 1u);
  EXPECT_EQ(mixed.maps.mixed[0].light.name, "sun");
  EXPECT_EQ(mixed.maps.mixed[0].channel, 0);
  ASSERT_EQ(full.maps.pages.size(), mixed.maps.pages.size());
  std::vector<float> error;
  double sum_full = 0.0, sum_rebuilt = 0.0;
  int shadowed = 0, penumbra = 0, lit = 0;
  for (std::size_t p = 0; p < full.maps.pages.size(); ++p) {
    const Page& a = full.maps.pages[p];
    const Page& b = mixed.maps.pages[p];
    ASSERT_EQ(b.shadowmask.size(), b.irradiance.size());
    EXPECT_TRUE(a.shadowmask.empty());
    for (std::size_t i = 0; i < a.state.size(); ++i) {
      if (a.state[i] != TexelState::valid || b.state[i] != TexelState::valid) continue;
      const float mask = b.shadowmask[i][0];
      const glm::vec3 sun = kSunE * std::max(0.0f, glm::dot(b.normal[i], -kSunTravel)) * glm::vec3(mask);
      const glm::vec3 rebuilt = b.irradiance[i] + sun;
      error.push_back(std::fabs(lum(rebuilt) - lum(a.irradiance[i])) / lum(a.irradiance[i]));
      sum_full += lum(a.irradiance[i]);
      sum_rebuilt += lum(rebuilt);
      if (b.normal[i].y > 0.9f) {  // the floor
        shadowed += mask < 0.02f;
        penumbra += mask > 0.1f && mask < 0.9f;
        lit += mask > 0.98f;
      }
      EXPECT_GE(mask, 0.0f);
      EXPECT_LE(mask, 1.0f);
    }
  }
  ASSERT_GT(error.size(), 500u);
  std::sort(error.begin(), error.end());
  const float median = error[error.size() / 2], p90 = error[error.size() * 9 / 10];
  std::printf("rebuilt against full: median %.2f%%, p90 %.2f%%, total %.2f%%; floor texels shadowed %d, penumbra "
              "%d, lit %d\n",
              100.0 * median, 100.0 * p90, 100.0 * (sum_rebuilt / sum_full - 1.0), shadowed, penumbra, lit);
  EXPECT_LT(median, 0.02f);
  EXPECT_LT(p90, 0.05f);
  EXPECT_NEAR(sum_rebuilt / sum_full, 1.0, 0.01);
  EXPECT_GT(shadowed, 20);
  EXPECT_GT(penumbra, 10);
  EXPECT_GT(lit, 500);
}

// Five point lights over one spot (all light the texels under it) and one far away that reaches none of
// theirs: four channels for the five, the fifth baked into E with a warning, and the far one shares
// channel 0.
TEST(Shadowmask, LightsThatShareTexelsTakeDifferentChannels) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-6, 0, -2}, {0, 0, 4}, {12, 0, 0}, 4);
  for (int k = 0; k < 6; ++k) {
    scene::Light l;
    l.name = "lamp" + std::to_string(k);
    l.position = k < 5 ? glm::vec3(-3.0f + 0.1f * float(k), 1.0f, 0.0f) : glm::vec3(4.0f, 1.0f, 0.0f);
    l.range = 2.0f;
    l.intensity = 2.0f;
    l.mixed = true;
    s.lights.push_back(l);
  }
  BakeOptions o;
  o.samples = 16;
  o.bounces = 0;
  const Baked b = baked_ok(s, 4.0f, o);
  ASSERT_EQ(b.maps.mixed.size(), 5u);
  std::vector<int> channel(6, -1);
  for (const MixedLight& m : b.maps.mixed)
    for (int k = 0; k < 6; ++k)
      if (m.light.name == "lamp" + std::to_string(k)) channel[k] = m.channel;
  EXPECT_EQ(channel, (std::vector<int>{0, 1, 2, 3, -1, 0}));
  ASSERT_FALSE(b.maps.warnings.empty());
  EXPECT_NE(b.maps.warnings.back().find("'lamp4'"), std::string::npos) << b.maps.warnings.back();
  // lamp4 is in E: the texels under the lamps hold its light, and nothing of the far lamp's.
  float under = 0.0f, far = 0.0f;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i];
    if (std::fabs(p.x + 2.8f) < 0.3f && std::fabs(p.z) < 0.3f) under = std::max(under, page.irradiance[i].g);
    if (std::fabs(p.x - 4.0f) < 0.3f && std::fabs(p.z) < 0.3f) far = std::max(far, page.irradiance[i].g);
  });
  EXPECT_GT(under, 0.5f);
  EXPECT_EQ(far, 0.0f);
}

TEST(Shadowmask, UnknownNamesAndThePathTracerAreUsageErrors) {
  const scene::Scene s = floor_and_box();
  BakeOptions o = sunlit(false);
  o.mixed_lights = {"moon"};
  Baked b = bake_scene(s, 4.0f, o);
  EXPECT_NE(b.error.find("mixed light 'moon'"), std::string::npos) << b.error;
  o = sunlit(true);
  o.indirect = Indirect::path;
  b = bake_scene(s, 4.0f, o);
  EXPECT_NE(b.error.find("indirect cache"), std::string::npos) << b.error;
}

}  // namespace
}  // namespace kiln::bake::test
