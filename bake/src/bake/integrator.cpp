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
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr std::uint32_t kValidityPair = 0xFFFFu;  // a dimension pair that no path vertex uses

}  // namespace

bool Integrator::valid(const SurfacePoint& sp, std::uint32_t stream, RayCount& rays) const {
  const int n = options_.validity_rays;
  if (n <= 0) return true;
  const sampling::Sampler2D sampler(options_.seed, stream, kValidityPair);
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  int hits = 0, back = 0;
  for (int i = 0; i < n; ++i) {
    const auto u = sampler(std::uint32_t(i));
    const glm::vec3 d = cosine_direction(sp.geometric_normal, u.x, u.y);
    Hit hit;
    ++rays.closest;
    if (!tracer_.intersect(origin, d, std::numeric_limits<float>::infinity(), hit)) continue;
    ++hits;
    if (glm::dot(d, surfaces_.face_normal(hit.instance, hit.triangle)) > 0.0f &&
        !surfaces_.material(hit.instance).double_sided)
      ++back;
  }
  return !(hits > 0 && float(back) > options_.backface_fraction * float(hits));
}

bool Integrator::same_side(const SurfacePoint& a, const SurfacePoint& b, float lift, RayCount& rays) const {
  const glm::vec3 from = a.position + lift * a.geometric_normal, to = b.position + lift * b.geometric_normal;
  const glm::vec3 d = to - from;
  const float len = glm::length(d);
  if (!(len > 0.0f)) return true;
  ++rays.shadow;
  return !tracer_.occluded(from, d / len, len);
}

PointEstimate Integrator::estimate(const SurfacePoint& start, std::uint32_t stream, int paths,
                                   RayCount& rays, const std::function<bool()>& keep_going) const {
  PointEstimate sum;
  const std::uint32_t seed = options_.seed;
  const bool want_ao = options_.ao_distance > 0.0f;
  // Paths run in waves of up to kWave, one segment of every path after another: the first segments all
  // leave the same point and the shadow rays of one vertex depth head for the same lights, which keeps
  // Embree's traversal coherent. The result is the same as path after path (same sample dimensions).
  constexpr int kWave = 64;
  struct PathState {
    SurfacePoint sp;
    glm::vec3 beta;
    std::uint32_t index;
    bool alive;
  };
  std::array<PathState, kWave> wave;
  // Delta lights seen from the start point give every path the same value: trace them once.
  const bool punctual_once = lights_.punctual_is_deterministic();
  int traced = 0;
  for (int first = 0; first < paths; first += kWave) {
    if (first > 0 && (first & 255) == 0 && keep_going && !keep_going()) break;
    const int m = std::min(kWave, paths - first);
    const VertexSamplers first_vertex(seed, stream, 0);
    for (int k = 0; k < m; ++k) {
      const auto index = std::uint32_t(first + k);
      wave[k] = {start, glm::vec3(kPi), index, true};
      sum.direct += lights_.estimate(tracer_, start, first_vertex, index, rays, !punctual_once);
    }
    traced += m;
    for (int bounce = 0;; ++bounce) {
      const VertexSamplers here(seed, stream, std::uint32_t(bounce)), next(seed, stream, std::uint32_t(bounce + 1));
      glm::vec3& out = bounce == 0 ? sum.direct : sum.indirect;
      bool any = false;
      // One segment of every live path.
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        ps.alive = false;
        const auto u = here.direction(ps.index);
        const glm::vec3 dir = cosine_direction(ps.sp.shading_normal, u.x, u.y);
        if (glm::dot(dir, ps.sp.geometric_normal) <= 0.0f) continue;  // below the face: blocked
        const float pdf_bsdf = glm::dot(dir, ps.sp.shading_normal) / kPi;
        Hit hit;
        ++rays.closest;
        const bool found = tracer_.intersect(offset_ray_origin(ps.sp.position, ps.sp.geometric_normal), dir,
                                             std::numeric_limits<float>::infinity(), hit);
        if (bounce == 0 && want_ao) {
          const float d = found ? hit.t : std::numeric_limits<float>::infinity();
          if (d >= options_.ao_distance) sum.ao += 1.0f;
          else if (options_.ao_falloff > 0.0f) sum.ao += std::pow(d / options_.ao_distance, options_.ao_falloff);
        }
        if (!found) {
          const float pdf_env = lights_.environment_pdf(dir);
          out += ps.beta * lights_.environment(dir) * (pdf_env > 0.0f ? power_heuristic(pdf_bsdf, pdf_env) : 1.0f);
          continue;
        }
        const glm::vec3 ng = surfaces_.face_normal(hit.instance, hit.triangle);
        const bool front = glm::dot(dir, ng) < 0.0f;
        if (surfaces_.material(hit.instance).emits()) {
          const glm::vec3 le = surfaces_.emission(hit.instance, hit.triangle, hit.b1, hit.b2, front);
          if (le.x > 0.0f || le.y > 0.0f || le.z > 0.0f) {
            const float pdf_light = lights_.emissive_pdf(hit.instance, hit.triangle, hit.t, std::fabs(glm::dot(dir, ng)));
            out += ps.beta * le * (pdf_light > 0.0f ? power_heuristic(pdf_bsdf, pdf_light) : 1.0f);
          }
        }
        if (bounce >= options_.bounces) continue;
        const glm::vec3 rho = surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2);
        if (rho.x <= 0.0f && rho.y <= 0.0f && rho.z <= 0.0f) continue;
        SurfacePoint hp = surfaces_.point(hit.instance, hit.triangle, hit.b1, hit.b2);
        // Reflect at hp, on the side the ray arrived from.
        if (!front) {
          hp.geometric_normal = -hp.geometric_normal;
          hp.shading_normal = -hp.shading_normal;
        }
        ps.sp = hp;
        ps.beta *= rho;  // so that β/π × E_nee below is the old β × ρ/π × E_nee
        ps.alive = true;
        any = true;
      }
      if (!any) break;
      // Next-event estimation at the new vertices, then Russian roulette after the third bounce.
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        sum.indirect += ps.beta * (1.0f / kPi) *
                        lights_.estimate(tracer_, ps.sp, next, ps.index, rays);
        if (bounce + 1 > 3) {
          const float survive = std::clamp(std::max(ps.beta.x, std::max(ps.beta.y, ps.beta.z)) / kPi, 0.05f, 0.95f);
          const float r = next.pick_and_roulette(ps.index).y;
          if (r >= survive) ps.alive = false;
          else ps.beta /= survive;
        }
      }
    }
  }
  if (punctual_once && traced > 0) sum.direct += float(traced) * lights_.estimate_punctual_all(tracer_, start, rays);
  if (traced > 0) {
    const float inv = 1.0f / float(traced);
    sum.direct *= inv;
    sum.indirect *= inv;
    sum.ao *= inv;
  }
  return sum;
}

}  // namespace kiln::bake::detail
