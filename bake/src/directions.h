// Private to kiln::bake: the direction samplers of the hot path (path segments, validity rays, sun cones,
// disk and tube lights), inline so that a wave's loop over independent samples can interleave them.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

namespace kiln::bake::detail {

// An orthonormal basis (t, b) completing unit n (Duff et al. 2017).
inline void orthonormal_basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

// sin and cos of θ ∈ [−π/4, π/4] by their Taylor series to θ⁹ and θ⁸ (errors below 4e-7 and 3e-8):
// the sampling hot path needs no more, and libm's sincosf was 4% of a bake.
inline void sincos_quarter(float t, float& s, float& c) {
  const float t2 = t * t;
  s = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
  c = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320))));
}

// (cos 2πu, sin 2πu) for u in [0, 1), branch-free: the quadrant's centre angle (q + ½)·π/2 from a table,
// plus θ ∈ [−π/4, π/4) by sincos_quarter.
inline glm::vec2 unit_circle(float u) {
  constexpr float h = 0.70710678f;
  constexpr float centre_cos[4] = {h, -h, -h, h}, centre_sin[4] = {h, h, -h, -h};
  const float t = u * 4.0f;
  const int q = std::min(3, std::max(0, int(t)));
  float s, c;
  sincos_quarter((t - float(q) - 0.5f) * 1.57079633f, s, c);
  return {centre_cos[q] * c - centre_sin[q] * s, centre_sin[q] * c + centre_cos[q] * s};
}

// Uniform in the cone of directions within acos(cos_max) of the unit axis (pdf 1/(2π(1 − cos_max))).
// (t, b, axis) orthonormal; the result is unit by construction.
inline glm::vec3 cone_direction(const glm::vec3& axis, const glm::vec3& t, const glm::vec3& b, float cos_max, float u1,
                                float u2) {
  const float cos_t = 1.0f - u1 * (1.0f - cos_max);
  const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
  const glm::vec2 phi = unit_circle(u2);
  return sin_t * phi.x * t + sin_t * phi.y * b + cos_t * axis;
}

// Cosine-weighted direction (pdf cosθ/π) about unit n with (t, b, n) orthonormal, from a uniform point in
// [0, 1)²: Malley's method over Shirley & Chiu's concentric map of the square onto the disk, which keeps
// the stratification of the sample points.
inline glm::vec3 cosine_direction(const glm::vec3& n, const glm::vec3& t, const glm::vec3& bt, float u1, float u2) {
  const float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
  // Branch-free (the two wedges differ in which of a, b is the radius): one division, selects instead of
  // jumps, which mispredicted on every other sample.
  const bool wide = std::fabs(a) > std::fabs(b);
  const float r = wide ? a : b, other = wide ? b : a;
  const float ratio = r != 0.0f ? other / r : 0.0f;
  float s, c;
  sincos_quarter(0.78539816f * ratio, s, c);
  const float x = r * (wide ? c : s), y = r * (wide ? s : c);
  const float z = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
  return x * t + y * bt + z * n;  // unit: t, bt, n are orthonormal
}
inline glm::vec3 cosine_direction(const glm::vec3& n, float u1, float u2) {
  glm::vec3 t, b;
  orthonormal_basis(n, t, b);
  return cosine_direction(n, t, b, u1, u2);
}

}  // namespace kiln::bake::detail
