// SH9 projection and irradiance (Ramamoorthi & Hanrahan 2001, "An Efficient Representation for
// Irradiance Environment Maps"). Projection sums radiance × basis × the texel's exact solid angle, in
// double precision, row by row.
#include "kiln/probes/sh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kiln::probes {

std::array<double, 9> sh_basis(const glm::dvec3& d) {
  const double x = d.x, y = d.y, z = d.z;
  return {0.282095,
          0.488603 * y,
          0.488603 * z,
          0.488603 * x,
          1.092548 * x * y,
          1.092548 * y * z,
          0.315392 * (3.0 * z * z - 1.0),
          1.092548 * x * z,
          0.546274 * (x * x - y * y)};
}

SH9 project(const EquirectMap& map) {
  SH9 sh;
  for (int y = 0; y < map.height; ++y) {
    const double omega = texel_solid_angle(map, y);
    std::array<glm::dvec3, 9> row{};
    for (int x = 0; x < map.width; ++x) {
      const glm::dvec3 L(map.at(x, y));
      if (L.x == 0.0 && L.y == 0.0 && L.z == 0.0) continue;
      const auto b = sh_basis(glm::dvec3(texel_direction(map, x, y)));
      for (int k = 0; k < 9; ++k) row[k] += L * b[k];
    }
    for (int k = 0; k < 9; ++k) sh.c[k] += row[k] * omega;
  }
  return sh;
}

SH9 project_delta(const glm::dvec3& d, const glm::dvec3& phi) {
  SH9 sh;
  const auto b = sh_basis(d);
  for (int k = 0; k < 9; ++k) sh.c[k] = phi * b[k];
  return sh;
}

glm::dvec3 irradiance(const SH9& sh, const glm::dvec3& n) {
  static constexpr double kBand[9] = {M_PI,       2.0 * M_PI / 3.0, 2.0 * M_PI / 3.0, 2.0 * M_PI / 3.0, M_PI / 4.0,
                                      M_PI / 4.0, M_PI / 4.0,       M_PI / 4.0,       M_PI / 4.0};
  const auto b = sh_basis(n);
  glm::dvec3 e(0.0);
  for (int k = 0; k < 9; ++k) e += kBand[k] * sh.c[k] * b[k];
  return e;
}

double min_irradiance_luminance(const SH9& sh) {
  double lowest = std::numeric_limits<double>::infinity();
  const int n_theta = 64, n_phi = 128;
  for (int i = 0; i <= n_theta; ++i) {
    const double theta = M_PI * i / n_theta;
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2.0 * M_PI * j / n_phi;
      const glm::dvec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      const glm::dvec3 e = irradiance(sh, d);
      lowest = std::min(lowest, 0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z);
    }
  }
  return lowest;
}

SH9 window(const SH9& sh, double lambda) {
  SH9 out = sh;
  for (int i = 0; i < 9; ++i) {
    const int l = i == 0 ? 0 : i < 4 ? 1 : 2;
    const double ll = double(l * (l + 1));
    out.c[i] *= 1.0 / (1.0 + lambda * ll * ll);
  }
  return out;
}

double deringing_lambda(const SH9& sh) {
  // A tiny negative value from round-off is not ringing: measure against the mean irradiance.
  const double tolerance = -1e-6 * std::fabs(0.2126 * sh.c[0].x + 0.7152 * sh.c[0].y + 0.0722 * sh.c[0].z);
  if (min_irradiance_luminance(sh) >= tolerance) return 0.0;
  double lo = 0.0, hi = 1e-3;
  while (min_irradiance_luminance(window(sh, hi)) < tolerance && hi < 1e6) hi *= 2.0;
  while (hi - lo > 1e-3 * hi) {
    const double mid = 0.5 * (lo + hi);
    (min_irradiance_luminance(window(sh, mid)) < tolerance ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace kiln::probes
