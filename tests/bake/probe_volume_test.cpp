// Probe volumes (kiln/probes/volume.h) over probes captured in a baked scene: two 3 m rooms side by side,
// one open to a sun and a sky, one closed and dark, with a wall between them. Probe light must not leak
// through the wall: irradiance 20 cm from the wall in the dark room, for a normal facing the wall, stays
// under 5% of the same in the lit room. The inverse-distance blend of the nearest probes (what the runtime
// did per instance) is measured beside it.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"
#include "kiln/bake/probe_capture.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/volume.h"

namespace kiln::bake::test {
namespace {

// Room A (x < −h) without a ceiling, room B (x > h) closed; the wall between them is 2h thick.
scene::Scene two_rooms(float h) {
  scene::Scene s;
  add_material(s, glm::vec3(0.6f));
  const float lo_a = -3.0f - h, hi_b = 3.0f + h;
  add_box(s, 0, {lo_a, 0, 0}, {-h, 3, 3}, true, 3);
  s.instances.erase(s.instances.begin() + 3);  // room A's ceiling (faces: −x, +x, −y, +y, −z, +z)
  add_box(s, 0, {h, 0, 0}, {hi_b, 3, 3}, true, 3);
  return s;
}

probes::ProbeVolume captured_volume(const scene::Scene& s, const BakeOptions& o, glm::ivec3 counts) {
  const Baked b = baked_ok(s, 4.0f, o);
  const auto points = probe_grid(s, counts);
  ProbeCaptureOptions capture;
  capture.cube_size = 16;
  const scene::Bounds bounds = s.bounds();
  const glm::vec3 spacing = glm::vec3(bounds.size()) / glm::vec3(counts);
  capture.visibility_distance = 1.5f * glm::length(spacing);
  auto captured = capture_probes(s, b.atlas.atlas, b.atlas.instance_of_mesh, b.maps, o, points, capture);
  EXPECT_TRUE(captured) << captured.error().message;
  probes::ProbeVolume v;
  v.counts = counts;
  v.origin = glm::vec3(bounds.min) + 0.5f * spacing;
  v.spacing = spacing;
  v.visibility_size = capture.visibility_size;
  v.max_distance = capture.visibility_distance;
  if (!captured) return v;
  for (const CapturedProbe& cp : *captured) {
    probes::VolumeProbe p;
    p.position = cp.position;
    p.valid = cp.valid;
    if (cp.valid) p.sh = probes::project(probes::cube_to_equirect(cp.radiance, 64, 32));
    p.moments = cp.moments;
    v.probes.push_back(std::move(p));
  }
  return v;
}


TEST(ProbeVolume, NoLightLeaksThroughAWallIntoTheDarkRoom) {
  BakeOptions o;
  o.sky = glm::vec3(0.5f);
  scene::Light sun;
  sun.name = "sun";
  sun.type = scene::LightType::directional;
  sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
  sun.intensity = 5.0f;
  o.punctual_lights.push_back(sun);
  o.samples = 16;
  for (float h : {0.05f, 0.01f}) {  // walls of 10 cm and 2 cm
    const scene::Scene s = two_rooms(h);
    const probes::ProbeVolume v = captured_volume(s, o, {8, 4, 4});
    const glm::vec3 in_dark(h + 0.2f, 1.5f, 1.5f), in_lit(-h - 0.2f, 1.5f, 1.5f);
    const glm::vec3 to_wall_dark(-1, 0, 0), to_wall_lit(1, 0, 0);
    const double dark = probes::volume_irradiance(v, in_dark, to_wall_dark).y;
    const double lit = probes::volume_irradiance(v, in_lit, to_wall_lit).y;
    const double dark_plain = probes::volume_irradiance(v, in_dark, to_wall_dark, false).y;
    const double dark_nearest = probes::nearest_probes_irradiance(v, in_dark, to_wall_dark).y;
    const double lit_nearest = probes::nearest_probes_irradiance(v, in_lit, to_wall_lit).y;
    std::printf("wall %.0f cm: dark / lit room %.2f%% with visibility, %.1f%% trilinear without, %.1f%% by the "
                "nearest-probe blend (lit E %.3f)\n",
                200.0 * h, 100.0 * dark / lit, 100.0 * dark_plain / lit, 100.0 * dark_nearest / lit_nearest, lit);
    ASSERT_GT(lit, 0.1);
    EXPECT_LT(dark / lit, 0.05) << "wall " << 2 * h;
    EXPECT_GT(dark_plain / lit, 0.1) << "the scene must be one that leaks without visibility";
  }
}

TEST(ProbeVolume, OctahedralMapRoundTrips) {
  for (const glm::vec3& raw : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 2, -3), glm::vec3(-0.5f, 0.1f, -0.2f),
                               glm::vec3(0.3f, -0.9f, 0.1f)}) {
    const glm::vec3 d = glm::normalize(raw);
    const glm::vec2 uv = probes::octahedral_encode(d);
    EXPECT_GE(uv.x, 0.0f);
    EXPECT_LE(uv.y, 1.0f);
    EXPECT_NEAR(glm::dot(probes::octahedral_decode(uv), d), 1.0f, 1e-5f);
  }
}

}  // namespace
}  // namespace kiln::bake::test
