// Stages 3 and 4 at a surface point: validity and the path-traced irradiance estimate (integrator.h).
//
// E(x₀) = ∫ L(x₀ ← ω) cosθ dω. Cosine-weighted sampling (pdf cosθ/π) makes each path's weight start at
// π; at a hit x_k with albedo ρ the reflected radiance is ρ/π × E(x_k), so next-event estimation at x_k
// contributes β·ρ/π·E_nee and the continuation multiplies β by ρ (the cosine cancels against its pdf).
// Paths with k reflections are "direct" for k = 0 and "indirect" for 1 ≤ k ≤ bounces. An emitter hit by
// a continuation ray is weighted by the power heuristic against the light sampler's pdf, which
// LightSet::estimate weighs symmetrically, so each emitter is counted once.
#include "integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr std::uint32_t kValidityPair = 0xFFFFu;  // a dimension pair that no path vertex uses

}  // namespace

bool Integrator::valid(const SurfacePoint& sp, std::uint32_t stream, std::uint64_t& rays) const {
  const int n = options_.validity_rays;
  if (n <= 0) return true;
  const sampling::Sampler2D sampler(options_.seed, stream, kValidityPair);
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  int hits = 0, back = 0;
  for (int i = 0; i < n; ++i) {
    const auto u = sampler(std::uint32_t(i));
    const glm::vec3 d = cosine_direction(sp.geometric_normal, u.x, u.y);
    Hit hit;
    ++rays;
    if (!tracer_.intersect(origin, d, std::numeric_limits<float>::infinity(), hit)) continue;
    ++hits;
    if (glm::dot(d, surfaces_.face_normal(hit.instance, hit.triangle)) > 0.0f &&
        !surfaces_.material(hit.instance).double_sided)
      ++back;
  }
  return !(hits > 0 && float(back) > options_.backface_fraction * float(hits));
}

bool Integrator::same_side(const SurfacePoint& a, const SurfacePoint& b, float lift, std::uint64_t& rays) const {
  const glm::vec3 from = a.position + lift * a.geometric_normal, to = b.position + lift * b.geometric_normal;
  const glm::vec3 d = to - from;
  const float len = glm::length(d);
  if (!(len > 0.0f)) return true;
  ++rays;
  return !tracer_.occluded(from, d / len, len);
}

PointEstimate Integrator::estimate(const SurfacePoint& start, std::uint32_t stream, int paths,
                                   std::uint64_t& rays, const std::function<bool()>& keep_going) const {
  PointEstimate sum;
  const std::uint32_t seed = options_.seed;
  const bool want_ao = options_.ao_distance > 0.0f;
  for (int i = 0; i < paths; ++i) {
    if ((i & 255) == 255 && keep_going && !keep_going()) break;
    const auto index = std::uint32_t(i);
    sum.direct += lights_.estimate(tracer_, start, seed, stream, 0, index, rays);

    SurfacePoint sp = start;
    glm::vec3 beta(kPi);
    for (int bounce = 0;; ++bounce) {
      const std::uint32_t base = std::uint32_t(bounce) * kPairsPerVertex;
      const auto u = sampling::Sampler2D(seed, stream, base + kSlotDirection)(index);
      const glm::vec3 dir = cosine_direction(sp.shading_normal, u.x, u.y);
      const float cos_n = glm::dot(dir, sp.shading_normal);
      if (glm::dot(dir, sp.geometric_normal) <= 0.0f) break;  // below the face: blocked
      const float pdf_bsdf = cos_n / kPi;
      glm::vec3& out = bounce == 0 ? sum.direct : sum.indirect;

      Hit hit;
      ++rays;
      const bool found = tracer_.intersect(offset_ray_origin(sp.position, sp.geometric_normal), dir,
                                           std::numeric_limits<float>::infinity(), hit);
      if (bounce == 0 && want_ao) {
        const float d = found ? hit.t : std::numeric_limits<float>::infinity();
        if (d >= options_.ao_distance) sum.ao += 1.0f;
        else if (options_.ao_falloff > 0.0f) sum.ao += std::pow(d / options_.ao_distance, options_.ao_falloff);
      }
      if (!found) {
        const float pdf_env = lights_.environment_pdf(dir);
        out += beta * lights_.environment(dir) * (pdf_env > 0.0f ? power_heuristic(pdf_bsdf, pdf_env) : 1.0f);
        break;
      }
      SurfacePoint hp = surfaces_.point(hit.instance, hit.triangle, hit.b1, hit.b2);
      const bool front = glm::dot(dir, hp.geometric_normal) < 0.0f;
      const glm::vec3 le = surfaces_.emission(hit.instance, hit.triangle, hit.b1, hit.b2, front);
      if (le.x > 0.0f || le.y > 0.0f || le.z > 0.0f) {
        const float pdf_light =
            lights_.emissive_pdf(hit.instance, hit.triangle, hit.t, std::fabs(glm::dot(dir, hp.geometric_normal)));
        out += beta * le * (pdf_light > 0.0f ? power_heuristic(pdf_bsdf, pdf_light) : 1.0f);
      }
      if (bounce >= options_.bounces) break;

      // Reflect at hp, on the side the ray arrived from.
      if (!front) {
        hp.geometric_normal = -hp.geometric_normal;
        hp.shading_normal = -hp.shading_normal;
      }
      const glm::vec3 rho = surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2);
      if (rho.x <= 0.0f && rho.y <= 0.0f && rho.z <= 0.0f) break;
      sum.indirect += beta * rho * (1.0f / kPi) *
                      lights_.estimate(tracer_, hp, seed, stream, std::uint32_t(bounce + 1), index, rays);
      beta *= rho;
      if (bounce + 1 > 3) {  // Russian roulette, only after the third bounce
        const float survive = std::clamp(std::max(beta.x, std::max(beta.y, beta.z)) / kPi, 0.05f, 0.95f);
        const float r = sampling::Sampler2D(seed, stream, base + kPairsPerVertex + kSlotPickAndRoulette)(index).y;
        if (r >= survive) break;
        beta /= survive;
      }
      sp = hp;
    }
  }
  if (paths > 0) {
    const float inv = 1.0f / float(paths);
    sum.direct *= inv;
    sum.indirect *= inv;
    sum.ao *= inv;
  }
  return sum;
}

}  // namespace kiln::bake::detail
