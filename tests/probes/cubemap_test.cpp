// Cube maps: docs/formats.md's face conventions, texel solid angles, and the equirect ↔ cube round trip.
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/cubemap.h"
#include "kiln/probes/sh.h"

namespace kiln::probes {
namespace {

TEST(Cube, FacesFollowTheDesignTable) {
  glm::vec2 st;
  EXPECT_EQ(cube_face({1, 0, 0}, st), 0);
  EXPECT_EQ(cube_face({-1, 0, 0}, st), 1);
  EXPECT_EQ(cube_face({0, 1, 0}, st), 2);
  EXPECT_EQ(cube_face({0, -1, 0}, st), 3);
  EXPECT_EQ(cube_face({0, 0, 1}, st), 4);
  EXPECT_EQ(cube_face({0, 0, -1}, st), 5);
  // +X: (sc, tc) = (−z, −y): a direction towards −z and +y lands at large s, small t.
  EXPECT_EQ(cube_face(glm::normalize(glm::vec3(1, 0.5f, -0.5f)), st), 0);
  EXPECT_NEAR(st.x, 0.75f, 1e-6f);
  EXPECT_NEAR(st.y, 0.25f, 1e-6f);
  // +Y: (x, z).
  EXPECT_EQ(cube_face(glm::normalize(glm::vec3(0.5f, 1, 0.5f)), st), 2);
  EXPECT_NEAR(st.x, 0.75f, 1e-6f);
  EXPECT_NEAR(st.y, 0.75f, 1e-6f);
}

TEST(Cube, DirectionsRoundTrip) {
  CubeMap c = make_cube(8);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        glm::vec2 st;
        glm::vec3 d = texel_direction(c, f, x, y);
        ASSERT_EQ(cube_face(d, st), f);
        EXPECT_NEAR(st.x, (x + 0.5f) / 8, 1e-5f);
        EXPECT_NEAR(st.y, (y + 0.5f) / 8, 1e-5f);
      }
}

TEST(Cube, TexelSolidAnglesSumToTheSphere) {
  for (int size : {1, 3, 16, 64}) {
    CubeMap c = make_cube(size);
    double sum = 0.0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) sum += 6.0 * texel_solid_angle(c, x, y);
    EXPECT_NEAR(sum, 4.0 * M_PI, 1e-9) << size;
  }
  // A whole face is a sixth of the sphere; a corner texel is smaller than a centre one.
  CubeMap c = make_cube(16);
  EXPECT_LT(texel_solid_angle(c, 0, 0), texel_solid_angle(c, 8, 8));
}

// A smooth map: radiance varies with direction as 1 + 0.5 x + 0.3 y² (so bilinear error is small).
EquirectMap smooth_map(int w, int h) {
  EquirectMap m = constant_equirect(w, h, glm::vec3(0.0f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::vec3 d = texel_direction(m, x, y);
      m.radiance[std::size_t(y) * w + x] = glm::vec3(1.0f + 0.5f * d.x + 0.3f * d.y * d.y, 2.0f, 0.5f + 0.25f * d.z);
    }
  return m;
}

TEST(Cube, EquirectCubeEquirectRoundTrip) {
  EquirectMap src = smooth_map(256, 128);
  CubeMap cube = equirect_to_cube(src, 64);
  EquirectMap back = cube_to_equirect(cube, 256, 128);
  double worst = 0.0;
  for (std::size_t i = 0; i < src.radiance.size(); ++i)
    worst = std::max(worst, double(glm::length(src.radiance[i] - back.radiance[i])));
  EXPECT_LT(worst, 0.03);
  // A constant map stays exactly constant.
  CubeMap flat = equirect_to_cube(constant_equirect(64, 32, glm::vec3(3.0f)), 16);
  for (const auto& face : flat.faces)
    for (const auto& t : face) EXPECT_NEAR(t.x, 3.0f, 1e-5f);
}

TEST(Cube, CubeKeepsTheSphericalIntegral) {
  // ∫ L dω over the cube (texel solid angles) equals the same integral over the equirect source.
  EquirectMap src = smooth_map(512, 256);
  double want = 0.0;
  for (int y = 0; y < src.height; ++y)
    for (int x = 0; x < src.width; ++x) want += src.at(x, y).x * kiln::probes::texel_solid_angle(src, y);
  CubeMap cube = equirect_to_cube(src, 32);
  double got = 0.0;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) got += cube.at(f, x, y).x * texel_solid_angle(cube, x, y);
  EXPECT_NEAR(got, want, 1e-3 * want);
}

}  // namespace
}  // namespace kiln::probes
