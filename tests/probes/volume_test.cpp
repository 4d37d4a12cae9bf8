// kiln/probes/volume.h on synthetic grids: trilinear blending of constant probes, continuity across cells,
// invalid probes never used, and the visibility weight that drops a probe behind a surface.
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/volume.h"

namespace kiln::probes {
namespace {

// SH9 of a constant radiance L: irradiance π L for every normal.
SH9 constant_sh(double radiance) {
  SH9 sh;
  sh.c[0] = glm::dvec3(radiance * 2.0 * std::sqrt(std::acos(-1.0)));
  return sh;
}

// nx × 2 × 2 probes 1 m apart from the origin, probe i along x of radiance value(i), all seeing open space
// (every moment at max_distance) unless `moments` is false.
ProbeVolume grid(int nx, double (*value)(int), bool moments = true) {
  ProbeVolume v;
  v.counts = {nx, 2, 2};
  v.spacing = glm::vec3(1.0f);
  v.visibility_size = moments ? 4 : 0;
  v.max_distance = 10.0f;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < nx; ++i) {
        VolumeProbe p;
        p.position = glm::vec3(float(i), float(j), float(k));
        p.valid = true;
        p.sh = constant_sh(value(i));
        if (moments) p.moments.assign(16, glm::vec2(10.0f, 100.0f));
        v.probes.push_back(p);
      }
  return v;
}

double e_at(const ProbeVolume& v, glm::vec3 x, glm::vec3 n = glm::vec3(0, 0, 1)) {
  return volume_irradiance(v, x, n).x / std::acos(-1.0);
}

TEST(Volume, ConstantProbesGiveTheirRadianceAndBlendAcrossCellsContinuously) {
  const ProbeVolume same = grid(3, [](int) { return 2.0; });
  EXPECT_NEAR(e_at(same, {0.3f, 0.4f, 0.6f}), 2.0, 1e-5);
  EXPECT_NEAR(e_at(same, {5.0f, -3.0f, 0.5f}), 2.0, 1e-5);  // outside: the nearest cell, clamped
  // Radiance 0, 1, 2 along x: continuous through x = 1, where two cells meet.
  const ProbeVolume ramp = grid(3, [](int i) { return double(i); });
  const double below = e_at(ramp, {0.999f, 0.5f, 0.5f}), above = e_at(ramp, {1.001f, 0.5f, 0.5f});
  EXPECT_NEAR(below, above, 0.01);
  EXPECT_GT(e_at(ramp, {1.8f, 0.5f, 0.5f}), e_at(ramp, {1.2f, 0.5f, 0.5f}));
}

TEST(Volume, InvalidProbesAreNeverUsed) {
  ProbeVolume v = grid(2, [](int) { return 1.0; });
  v.probes[0].valid = false;
  v.probes[0].sh = constant_sh(1000.0);
  for (const glm::vec3& x : {glm::vec3(0.0f), glm::vec3(0.1f, 0.2f, 0.1f), glm::vec3(0.9f, 0.9f, 0.9f)})
    EXPECT_NEAR(e_at(v, x), 1.0, 1e-5) << x.x << "," << x.y << "," << x.z;
}

TEST(Volume, AProbeBehindASurfaceItSawIsDropped) {
  // Probe radiance 0 at x = 0 and 1 at x = 1; the x = 1 probes saw a surface 0.3 m away in every
  // direction. At x = 0.5 (0.5 m from them, beyond what they saw) they weigh almost nothing; without the
  // visibility weight the point gets half their light.
  ProbeVolume v = grid(2, [](int i) { return double(i); });
  for (auto& p : v.probes)
    if (p.position.x > 0.5f) p.moments.assign(16, glm::vec2(0.3f, 0.09f + 1e-4f));
  const glm::vec3 x(0.5f, 0.5f, 0.5f), n(0, 1, 0);
  EXPECT_LT(volume_irradiance(v, x, n).x / std::acos(-1.0), 0.01);
  EXPECT_NEAR(volume_irradiance(v, x, n, false).x / std::acos(-1.0), 0.5, 1e-5);
}

}  // namespace
}  // namespace kiln::probes
