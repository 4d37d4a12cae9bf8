// Private to kiln::bake: stage 1, the Embree 3 scene of every instance, in world space.
//
// One triangle geometry per scene instance (geomID = instance index, primID = triangle). MASK materials
// get intersection and occlusion filters that reject hits where alpha < cutoff, so foliage casts
// alpha-tested shadows. Embree's errors are collected by the device callback and returned as ours.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "kiln/core/result.h"
#include "surface.h"

namespace kiln::bake::detail {

// Rays traced, by kind: closest-hit (validity, path segments) and occlusion (shadow rays).
struct RayCount {
  std::uint64_t closest = 0;
  std::uint64_t shadow = 0;
  std::uint64_t total() const { return closest + shadow; }
};

struct Hit {
  float t = 0.0f;
  std::uint32_t instance = 0;
  std::uint32_t triangle = 0;
  float b1 = 0.0f, b2 = 0.0f;  // barycentrics of vertices 1 and 2
};

class Tracer {
 public:
  // `threads` 0: Embree's default (all cores). Fails with ErrorCode::internal when Embree does.
  static Result<std::unique_ptr<Tracer>> build(const SceneSurfaces& surfaces, int threads);
  ~Tracer();
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  // Closest hit along origin + t·direction, t in (0, t_max); false when nothing is hit.
  bool intersect(const glm::vec3& origin, const glm::vec3& direction, float t_max, Hit& hit) const;
  // True when anything lies along the segment (0, t_max).
  bool occluded(const glm::vec3& origin, const glm::vec3& direction, float t_max) const;

  // The first error Embree reported since the last call, or empty.
  std::string take_error() const;

  struct Impl;  // Embree handles and the error slot (tracer.cpp)

 private:
  Tracer() = default;
  std::unique_ptr<Impl> impl_;
};

// Moves a ray origin off the surface along `normal` (unit, on the side the ray leaves by), by an amount
// that scales with the magnitude of the coordinates: Wächter & Binder, "A Fast and Robust Method for
// Avoiding Self-Intersection" (Ray Tracing Gems, ch. 6). Works from millimetre props to kilometre terrain.
inline glm::vec3 offset_ray_origin(const glm::vec3& p, const glm::vec3& n) {
  // Constants of the paper: below |x| = 1/32 a fixed float offset, above it an offset of 256·n ULPs.
  constexpr float kOrigin = 1.0f / 32.0f, kFloatScale = 1.0f / 65536.0f, kIntScale = 256.0f;
  glm::vec3 out;
  for (int a = 0; a < 3; ++a) {
    const int of = int(kIntScale * n[a]);
    const std::int32_t bits = std::bit_cast<std::int32_t>(p[a]);
    const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -of : of));
    out[a] = std::fabs(p[a]) < kOrigin ? p[a] + kFloatScale * n[a] : moved;
  }
  return out;
}

// False when geometry lies between the two points lifted off their surfaces by `lift` metres: they are
// on two sides of a wall (or of anything else) that one texel spans.
inline bool same_side(const Tracer& tracer, const SurfacePoint& a, const SurfacePoint& b, float lift, RayCount& rays) {
  const glm::vec3 from = a.position + lift * a.geometric_normal, to = b.position + lift * b.geometric_normal;
  const glm::vec3 d = to - from;
  const float len = glm::length(d);
  if (!(len > 0.0f)) return true;
  ++rays.shadow;
  return !tracer.occluded(from, d / len, len);
}

// Flush-to-zero and denormals-are-zero for the calling thread, as Embree asks of every tracing thread.
void set_flush_denormals();

}  // namespace kiln::bake::detail
