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

constexpr float kPi = std::numbers::pi_v<float>, kInvPi = std::numbers::inv_pi_v<float>;
constexpr std::uint32_t kValidityPair = 0xFFFFu;  // a dimension pair that no path vertex uses
constexpr int kMaxAutoBounces = 64;               // --bounces auto: paths end by Russian roulette

}  // namespace

bool Integrator::valid(const SurfacePoint& sp, std::uint32_t stream, RayCount& rays) const {
  const int n = options_.validity_rays;
  if (n <= 0) return true;
  const sampling::Sampler2D sampler(options_.seed, stream, kValidityPair);
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  // All directions first, then all rays: the sampling arithmetic of one ray does not wait behind another.
  constexpr int kBatch = 64;
  std::array<glm::vec3, kBatch> dirs;
  glm::vec3 t, b;
  orthonormal_basis(sp.geometric_normal, t, b);
  int hits = 0, back = 0;
  for (int first = 0; first < n; first += kBatch) {
    const int m = std::min(kBatch, n - first);
    for (int i = 0; i < m; ++i) {
      const auto u = sampler(std::uint32_t(first + i));
      dirs[i] = cosine_direction(sp.geometric_normal, t, b, u.x, u.y);
    }
    rays.closest += std::uint64_t(m);
    for (int i = 0; i < m; ++i) {
      Hit hit;
      if (!tracer_.intersect(origin, dirs[i], std::numeric_limits<float>::infinity(), hit)) continue;
      ++hits;
      if (glm::dot(dirs[i], surfaces_.face_normal(hit.instance, hit.triangle)) > 0.0f &&
          !surfaces_.double_sided(hit.instance))
        ++back;
    }
  }
  return !(hits > 0 && float(back) > options_.backface_fraction * float(hits));
}

PointEstimate Integrator::estimate(const SurfacePoint& start, std::uint32_t stream, int paths, RayCount& rays,
                                   const std::function<bool()>& keep_going) const {
  const std::uint32_t seed = options_.seed;
  const bool want_ao = options_.ao_distance > 0.0f;
  const int bounces = options_.bounces < 0 ? kMaxAutoBounces : options_.bounces;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  enum : std::uint32_t { kDirect = 0, kIndirect = 1 };
  std::array<glm::vec3, 2> sums{glm::vec3(0.0f), glm::vec3(0.0f)};  // direct, indirect
  float ao = 0.0f;
  // Paths run in waves of up to kWave, one segment of every path after another, and each segment in
  // phases over the whole wave — sample every direction, trace every ray, shade every hit, sample every
  // light, trace every shadow ray — so that the arithmetic of independent paths overlaps (instead of
  // one path's chain of dependent latencies waiting behind each ray) and the first segments, which all
  // leave the same point, reach Embree one after another. The result is the same estimator as path
  // after path, with the same sample dimensions.
  constexpr int kWave = 64;
  struct PathState {
    SurfacePoint sp;
    glm::vec3 beta;
    glm::vec3 origin, dir;
    float pdf_bsdf;
    Hit hit;
    std::uint32_t index;
    bool alive, found;
  };
  // Scratch kept per thread: estimate runs once per texel point, and clearing 64 path states and
  // allocating the shadow batch each time showed in profiles.
  struct Scratch {
    std::array<PathState, kWave> wave;
    std::vector<ShadowRay> shadow;
  };
  thread_local Scratch scratch;
  auto& wave = scratch.wave;
  auto& shadow = scratch.shadow;
  // Delta lights seen from the start point give every path the same value: trace them once.
  const bool punctual_once = lights_.punctual_is_deterministic();
  glm::vec3 start_t, start_b;
  orthonormal_basis(start.shading_normal, start_t, start_b);
  int traced = 0;
  for (int first = 0; first < paths; first += kWave) {
    if (first > 0 && (first & 255) == 0 && keep_going && !keep_going()) break;
    const int m = std::min(kWave, paths - first);
    const VertexSamplers first_vertex(seed, stream, 0);
    shadow.clear();
    for (int k = 0; k < m; ++k) {
      const auto index = std::uint32_t(first + k);
      wave[k].sp = start;
      wave[k].beta = glm::vec3(kPi);
      wave[k].index = index;
      wave[k].alive = true;
      lights_.sample(start, first_vertex, index, glm::vec3(1.0f), kDirect, shadow,
                     punctual_once ? Punctual::none : Punctual::all);
    }
    trace_shadow_rays(tracer_, shadow, sums.data(), rays);
    traced += m;
    for (int bounce = 0;; ++bounce) {
      const VertexSamplers here(seed, stream, std::uint32_t(bounce)), next(seed, stream, std::uint32_t(bounce + 1));
      glm::vec3& out = sums[bounce == 0 ? kDirect : kIndirect];
      // Directions of every live path's next segment (the first ones all about the start's normal).
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        const auto u = here.direction(ps.index);
        ps.dir = bounce == 0 ? cosine_direction(start.shading_normal, start_t, start_b, u.x, u.y)
                             : cosine_direction(ps.sp.shading_normal, u.x, u.y);
        ps.pdf_bsdf = glm::dot(ps.dir, ps.sp.shading_normal) * kInvPi;
        ps.origin = offset_ray_origin(ps.sp.position, ps.sp.geometric_normal);
        ps.alive = glm::dot(ps.dir, ps.sp.geometric_normal) > 0.0f;  // below the face: blocked
      }
      // Their rays. A last segment in a scene where nothing emits only asks whether it escapes to the
      // sky: an occlusion ray, which Embree ends at the first hit instead of the closest.
      const bool visibility_only = bounce >= bounces && !surfaces_.any_emits() && !(bounce == 0 && want_ao);
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        if (visibility_only) {
          ++rays.shadow;
          ps.found = tracer_.occluded(ps.origin, ps.dir, kInf);
        } else {
          ++rays.closest;
          ps.found = tracer_.intersect(ps.origin, ps.dir, kInf, ps.hit);
        }
      }
      // What each ray found: AO, the environment or an emitter (MIS-weighted), and the next vertex.
      bool any = false;
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        ps.alive = false;
        const Hit& hit = ps.hit;
        if (bounce == 0 && want_ao) {
          const float d = ps.found ? hit.t : kInf;
          if (d >= options_.ao_distance)
            ao += 1.0f;
          else if (options_.ao_falloff > 0.0f)
            ao += std::pow(d / options_.ao_distance, options_.ao_falloff);
        }
        if (!ps.found) {
          const float pdf_env = lights_.environment_pdf(ps.dir);
          out +=
              ps.beta * lights_.environment(ps.dir) * (pdf_env > 0.0f ? power_heuristic(ps.pdf_bsdf, pdf_env) : 1.0f);
          continue;
        }
        if (visibility_only) continue;  // blocked, and what blocks it neither emits nor reflects further
        const glm::vec3 ng = surfaces_.face_normal(hit.instance, hit.triangle);
        const bool front = glm::dot(ps.dir, ng) < 0.0f;
        if (surfaces_.emits(hit.instance)) {
          const glm::vec3 le = surfaces_.emission(hit.instance, hit.triangle, hit.b1, hit.b2, front);
          if (le.x > 0.0f || le.y > 0.0f || le.z > 0.0f) {
            const float pdf_light =
                lights_.emissive_pdf(hit.instance, hit.triangle, hit.t, std::fabs(glm::dot(ps.dir, ng)));
            out += ps.beta * le * (pdf_light > 0.0f ? power_heuristic(ps.pdf_bsdf, pdf_light) : 1.0f);
          }
        }
        if (bounce >= bounces) continue;
        const glm::vec3 rho = surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2);
        if (rho.x <= 0.0f && rho.y <= 0.0f && rho.z <= 0.0f) continue;
        // Reflect at the hit, on the side the ray arrived from.
        surfaces_.point(hit.instance, hit.triangle, hit.b1, hit.b2, !front, ps.sp);
        ps.beta *= rho;  // so that β/π × E_nee below is the old β × ρ/π × E_nee
        ps.alive = true;
        any = true;
      }
      if (!any) break;
      // Next-event estimation at the new vertices (their shadow rays traced together), then Russian
      // roulette after the third bounce.
      shadow.clear();
      for (int k = 0; k < m; ++k) {
        PathState& ps = wave[k];
        if (!ps.alive) continue;
        lights_.sample(ps.sp, next, ps.index, ps.beta * kInvPi, kIndirect, shadow);
        if (bounce + 1 > 3) {
          const float survive = std::clamp(std::max(ps.beta.x, std::max(ps.beta.y, ps.beta.z)) * kInvPi, 0.05f, 0.95f);
          const float r = next.pick_and_roulette(ps.index).y;
          if (r >= survive)
            ps.alive = false;
          else
            ps.beta /= survive;
        }
      }
      trace_shadow_rays(tracer_, shadow, sums.data(), rays);
    }
  }
  if (punctual_once && traced > 0) {
    shadow.clear();
    lights_.sample_punctual_all(start, glm::vec3(float(traced)), kDirect, shadow);
    trace_shadow_rays(tracer_, shadow, sums.data(), rays);
  }
  PointEstimate sum;
  if (traced > 0) {
    const float inv = 1.0f / float(traced);
    sum.direct = sums[kDirect] * inv;
    sum.indirect = sums[kIndirect] * inv;
    sum.ao = ao * inv;
  }
  return sum;
}

}  // namespace kiln::bake::detail
