// kiln/probes/cubemap.h — cube maps in OpenGL's orientation (docs/formats.md "Units and conventions").
//
// Faces +X, −X, +Y, −Y, +Z, −Z. A direction picks the face of its largest axis ma, then
// (sc, tc) = +X: (−z, −y), −X: (z, −y), +Y: (x, z), −Y: (x, −z), +Z: (x, −y), −Z: (−x, −y);
// s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2, and row 0 of a face image is t = 0.
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/probes/environment.h"

namespace kiln::probes {

struct CubeMap {
  int size = 0;                                 // texels per face side
  std::array<std::vector<glm::vec3>, 6> faces;  // size × size each, row-major, row 0 = t near 0
  glm::vec3& at(int face, int x, int y) { return faces[face][std::size_t(y) * size + x]; }
  const glm::vec3& at(int face, int x, int y) const { return faces[face][std::size_t(y) * size + x]; }
};

CubeMap make_cube(int size, glm::vec3 value = glm::vec3(0.0f));

// Face and (s, t) ∈ [0, 1]² of a direction, and back.
int cube_face(const glm::vec3& d, glm::vec2& st);
glm::vec3 cube_direction(int face, const glm::vec2& st);  // unit
glm::vec3 texel_direction(const CubeMap& cube, int face, int x, int y);

// The exact solid angle of a texel: the area of its projection on the unit sphere (Driscoll's formula,
// Σ ±atan2(x y, √(x² + y² + 1)) over its corners on the face plane at distance 1).
double texel_solid_angle(const CubeMap& cube, int x, int y);

// Bilinear lookup with seamless wrapping across the ±π meridian and clamping at the poles.
glm::vec3 sample(const EquirectMap& map, const glm::vec3& d);

// Resampling that averages each destination texel over its area (a grid of sub-samples at least as
// fine as the source's texels), so large shrinks do not alias.
CubeMap equirect_to_cube(const EquirectMap& map, int size);
EquirectMap cube_to_equirect(const CubeMap& cube, int width, int height);

}  // namespace kiln::probes
