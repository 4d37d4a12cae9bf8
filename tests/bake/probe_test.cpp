// Probes captured in the baked scene: they see the sky, the lightmaps' light on surfaces, and step out of
// geometry.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"
#include "kiln/bake/probe_capture.h"

namespace kiln::bake::test {
namespace {

TEST(BakeProbes, AboveALitPlaneTheSkyIsLAndTheGroundRhoL) {
  // A wide floor of albedo ρ under a sky L: the lightmap holds E = π L, so the floor's radiance is ρ L.
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-50, 0, -50}, {0, 0, 100}, {100, 0, 0}, 1);
  BakeOptions o;
  o.samples = 16;
  o.bounces = 0;
  o.sky = glm::vec3(0.4f, 0.8f, 1.2f);
  const Baked b = baked_ok(s, 0.5f, o);
  const ProbePoint point{{0.0f, 1.0f, 0.0f}, "p", false};
  auto captured = capture_probes(s, b.atlas.atlas, b.atlas.instance_of_mesh, b.maps, o, {&point, 1});
  ASSERT_TRUE(captured) << captured.error().message;
  ASSERT_EQ(captured->size(), 1u);
  const CapturedProbe& p = (*captured)[0];
  EXPECT_TRUE(p.valid);
  EXPECT_FALSE(p.moved);
  std::size_t up = 0, down = 0;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < p.radiance.size; ++y)
      for (int x = 0; x < p.radiance.size; ++x) {
        const glm::vec3 d = probes::texel_direction(p.radiance, f, x, y);
        const glm::vec3 v = p.radiance.at(f, x, y);
        if (d.y > 0.1f) {
          EXPECT_NEAR(v.g, 0.8f, 1e-5f);
          ++up;
        } else if (d.y < -0.1f) {
          EXPECT_NEAR(v.g, 0.5f * 0.8f, 1e-3f);  // ρ L: the lightmap's π L × ρ/π
          ++down;
        }
      }
  EXPECT_GT(up, 1000u);
  EXPECT_GT(down, 1000u);
}

TEST(BakeProbes, InsideTheFurnaceEveryDirectionSeesLOverOneMinusRho) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f), glm::vec3(1.0f));
  add_box(s, 0, {-1, -1, -1}, {1, 1, 1}, true, 2);
  BakeOptions o;
  o.samples = 64;
  o.bounces = 16;
  const Baked b = baked_ok(s, 6.0f, o);
  const ProbePoint point{{0.2f, -0.1f, 0.3f}, "p", false};
  auto captured = capture_probes(s, b.atlas.atlas, b.atlas.instance_of_mesh, b.maps, o, {&point, 1});
  ASSERT_TRUE(captured) << captured.error().message;
  const CapturedProbe& p = (*captured)[0];
  ASSERT_TRUE(p.valid);
  double sum = 0;
  std::size_t n = 0;
  for (int f = 0; f < 6; ++f)
    for (const auto& v : p.radiance.faces[f]) {
      EXPECT_NEAR(v.g, 2.0f, 0.1f);  // L/(1 − ρ) = 2, within the lightmap's noise at 64 samples
      sum += v.g;
      ++n;
    }
  EXPECT_NEAR(sum / n, 2.0, 0.02);
}

TEST(BakeProbes, AProbeInsideABlockStepsOutOfIt) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-5, 0, -5}, {0, 0, 10}, {10, 0, 0}, 1);
  add_box(s, 0, {-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, false, 1, false);
  BakeOptions o;
  o.samples = 8;
  o.sky = glm::vec3(1.0f);
  const Baked b = baked_ok(s, 2.0f, o);
  const ProbePoint point{{0.0f, 0.8f, 0.1f}, "inside", false};  // nearest face: the top, 0.2 m up
  auto captured = capture_probes(s, b.atlas.atlas, b.atlas.instance_of_mesh, b.maps, o, {&point, 1});
  ASSERT_TRUE(captured) << captured.error().message;
  const CapturedProbe& p = (*captured)[0];
  EXPECT_TRUE(p.valid);
  EXPECT_TRUE(p.moved);
  const glm::vec3 q = p.position;
  const bool inside = std::fabs(q.x) < 0.5f && std::fabs(q.z) < 0.5f && q.y > 0.0f && q.y < 1.0f;
  EXPECT_FALSE(inside) << q.x << ", " << q.y << ", " << q.z;
  EXPECT_LT(glm::length(q - point.position), 0.6f);  // it stepped out through a near face
}

TEST(BakeProbes, GridCoversTheBoundsAtCellCentres) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_box(s, 0, {0, 0, 0}, {4, 2, 6}, true);
  const auto grid = probe_grid(s, {2, 1, 3});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0].position, glm::vec3(1, 1, 1));
  EXPECT_EQ(grid[5].position, glm::vec3(3, 1, 5));
}

}  // namespace
}  // namespace kiln::bake::test
