// Irradiance cube maps by SH9 and by cosine-weighted Monte Carlo, and the brute-force reference sum.
#include "kiln/probes/irradiance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_for.h>

#include "kiln/core/sampling.h"

namespace kiln::probes {

using sampling::radical_inverse;

namespace {

// A per-texel rotation of the Hammersley set (Cranley–Patterson on φ) from a hash of the texel.
double texel_offset(int face, int x, int y) {
  std::uint32_t h = std::uint32_t(face) * 73856093u ^ std::uint32_t(x) * 19349663u ^ std::uint32_t(y) * 83492791u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  return double(h) * 2.3283064365386963e-10;
}

// An orthonormal frame (t, b, n).
void frame(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
  glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  t = glm::normalize(glm::cross(a, n));
  b = glm::cross(n, t);
}

}  // namespace

CubeMap irradiance_cube_sh(const SH9& sh, int size) {
  CubeMap cube = make_cube(size);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)
        cube.at(f, x, y) = glm::vec3(irradiance(sh, glm::dvec3(texel_direction(cube, f, x, y))));
  return cube;
}

CubeMap irradiance_cube_mc(const EquirectMap& map, int size, int samples) {
  CubeMap cube = make_cube(size);
  tbb::parallel_for(0, 6 * size, [&](int row) {
    const int f = row / size, y = row % size;
    for (int x = 0; x < size; ++x) {
      const glm::dvec3 n(texel_direction(cube, f, x, y));
      glm::dvec3 t, b;
      frame(n, t, b);
      const double offset = texel_offset(f, x, y);
      glm::dvec3 sum(0.0);
      for (int k = 0; k < samples; ++k) {
        // Cosine-weighted: r = √u1, φ = 2π u2 on the disk, lifted to the hemisphere (Malley's method).
        const double u1 = (k + 0.5) / samples, u2 = std::fmod(radical_inverse(std::uint32_t(k)) + offset, 1.0);
        const double r = std::sqrt(u1), phi = 2.0 * M_PI * u2;
        const glm::dvec3 d = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * std::sqrt(std::max(0.0, 1.0 - u1));
        sum += glm::dvec3(sample(map, glm::vec3(d)));
      }
      cube.at(f, x, y) = glm::vec3(sum * (M_PI / samples));
    }
  });
  return cube;
}

glm::dvec3 irradiance_brute_force(const EquirectMap& map, const glm::dvec3& n) {
  glm::dvec3 e(0.0);
  for (int y = 0; y < map.height; ++y) {
    const double omega = texel_solid_angle(map, y);
    for (int x = 0; x < map.width; ++x) {
      const double c = glm::dot(n, glm::dvec3(texel_direction(map, x, y)));
      if (c > 0.0) e += glm::dvec3(map.at(x, y)) * (c * omega);
    }
  }
  return e;
}

}  // namespace kiln::probes
