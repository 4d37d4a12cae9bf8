// The direct pass and the bounce passes at one point (gather.h).
//
// Each sample's value is its estimate of E: cosine-weighted directions have pdf cosθ/π, so a ray that
// brings back radiance L contributes π L, and one that hits a surface of albedo ρ whose irradiance is E
// contributes ρ E. Samples run in waves of up to kWave — all directions, all rays, then the shading of
// every hit — so that the arithmetic of independent samples overlaps.
#include "gather.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "directions.h"
#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>, kInvPi = std::numbers::inv_pi_v<float>;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kWave = 64;
constexpr int kMaxVertices = 64;  // of a path that never reaches the cache, with --bounces auto

// μ(d) of a ray whose first hit is d away (infinity: none): 1 beyond ao_distance, (d / ao_distance)^k
// within it with a falloff k, else 0.
float ao_weight(float d, const BakeOptions& o) {
  if (d >= o.ao_distance) return 1.0f;
  return o.ao_falloff > 0.0f ? std::pow(d / o.ao_distance, o.ao_falloff) : 0.0f;
}

void add_sample(PointSamples& out, const glm::vec3& value) {
  const double l = luminance(value);
  out.sum += value;
  out.lum += l;
  out.lum2 += l * l;
  ++out.count;
}

struct Scratch {
  std::array<glm::vec3, kWave> dir, value, sky;
  std::array<glm::mat3, kWave> moment;
  std::array<float, kWave> pdf;
  std::array<Hit, kWave> hit;
  std::array<bool, kWave> alive, found;
  std::vector<ShadowRay> shadow;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

void keep_hit(bool found, const Hit& hit, KeptHit& keep) {
  keep = KeptHit();
  if (!found) return;
  keep.kind = KeptHit::Kind::path;
  keep.hit = {hit.instance, hit.triangle, hit.b1, hit.b2};
}

}  // namespace

glm::vec3 Gatherer::direct_fixed(const SurfacePoint& sp, RayCount& rays, glm::mat3* moment) const {
  if (!fixed_direct()) return glm::vec3(0.0f);
  std::vector<ShadowRay> batch;
  lights_.sample_punctual_all(sp, glm::vec3(1.0f), 0, batch, Punctual::baked);
  glm::vec3 e(0.0f);
  trace_shadow_rays(tracer_, batch, &e, rays, moment);
  return e;
}

void Gatherer::direct(const SurfacePoint& sp, std::uint32_t stream, int first, int count, PointSamples& out,
                      RayCount& rays, KeptHit* keep, const AlongRays* along) const {
  Scratch& s = scratch();
  const VertexSamplers samplers(options_.seed, stream, 0);
  const bool want_ao = options_.ao_distance > 0.0f;
  const bool want_moments = options_.directional != Directional::none;
  glm::vec3 t, b;
  orthonormal_basis(sp.shading_normal, t, b);
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  for (int begin = first; begin < first + count; begin += kWave) {
    const int m = std::min(kWave, first + count - begin);
    s.shadow.clear();
    for (int k = 0; k < m; ++k) {
      const auto index = std::uint32_t(begin + k);
      const auto u = samplers.direction(index);
      s.dir[k] = cosine_direction(sp.shading_normal, t, b, u.x, u.y);
      s.pdf[k] = glm::dot(s.dir[k], sp.shading_normal) * kInvPi;
      s.alive[k] = glm::dot(s.dir[k], sp.geometric_normal) > 0.0f;  // below the face: blocked
      s.value[k] = glm::vec3(0.0f);
      s.sky[k] = glm::vec3(0.0f);
      lights_.sample(sp, samplers, index, glm::vec3(1.0f), std::uint32_t(k), s.shadow,
                     fixed_direct() ? Punctual::none : Punctual::baked);
    }
    for (int k = 0; k < m; ++k) {
      s.found[k] = s.alive[k] && tracer_.intersect(origin, s.dir[k], kInf, s.hit[k]);
      rays.closest += s.alive[k];
    }
    if (keep && begin == 0 && m > 0)
      keep_hit(s.found[0], s.hit[0], *keep);
    for (int k = 0; k < m; ++k) {
      const Hit& hit = s.hit[k];
      if (want_ao && s.alive[k]) out.ao += ao_weight(s.found[k] ? hit.t : kInf, options_);
      if (!s.alive[k]) continue;
      if (!s.found[k]) {
        const float pdf_env = lights_.environment_pdf(s.dir[k]);
        s.sky[k] = kPi * lights_.environment(s.dir[k]) * (pdf_env > 0.0f ? power_heuristic(s.pdf[k], pdf_env) : 1.0f);
        s.value[k] += s.sky[k];
        continue;
      }
      const glm::vec3 ng = surfaces_.face_normal(hit.instance, hit.triangle);
      const bool front = glm::dot(s.dir[k], ng) < 0.0f;
      ++out.hits;
      if (!front && !surfaces_.double_sided(hit.instance)) ++out.back;
      if (!surfaces_.emits(hit.instance)) continue;
      const glm::vec3 le = surfaces_.emission(hit.instance, hit.triangle, hit.b1, hit.b2, front);
      if (le.x > 0.0f || le.y > 0.0f || le.z > 0.0f) {
        const float pdf_light =
            lights_.emissive_pdf(hit.instance, hit.triangle, hit.t, std::fabs(glm::dot(s.dir[k], ng)));
        s.value[k] += kPi * le * (pdf_light > 0.0f ? power_heuristic(s.pdf[k], pdf_light) : 1.0f);
      }
    }
    // Before the shadow rays add theirs: what the cosine-weighted ray itself brought came along s.dir.
    if (want_moments)
      for (int k = 0; k < m; ++k) s.moment[k] = moment_of(s.value[k], s.dir[k]);
    trace_shadow_rays(tracer_, s.shadow, s.value.data(), rays, want_moments ? s.moment.data() : nullptr);
    for (int k = 0; k < m; ++k) {
      add_sample(out, s.value[k]);
      out.sky += s.sky[k];
      if (want_moments) out.moment += s.moment[k];
    }
    // After the shadow rays: a path that goes on reuses their scratch.
    if (!along) continue;
    const std::uint32_t pass_stream = sampling::hash_combine(stream, std::uint32_t(along->pass));
    // A ray brings back either sky or bounce light, so the two are anti-correlated: the denoiser filters
    // their sum, whose spread the samples also keep.
    for (int k = 0; k < m; ++k) {
      const glm::vec3 bounce = s.found[k] ? gathered(s.hit[k], s.dir[k], pass_stream, std::uint32_t(begin + k),
                                                     along->previous, rays)
                                          : glm::vec3(0.0f);
      add_sample(*along->out, bounce);
      if (want_moments) along->out->moment += moment_of(bounce, s.dir[k]);
      const double l = luminance(bounce + s.sky[k]);
      along->out->with_sky += l;
      along->out->with_sky2 += l * l;
    }
  }
}

glm::vec3 Gatherer::first_direction(const SurfacePoint& sp, std::uint32_t stream) const {
  // Direct sample 0's direction, as direct() drew it.
  const VertexSamplers samplers(options_.seed, stream, 0);
  glm::vec3 t, b;
  orthonormal_basis(sp.shading_normal, t, b);
  const auto u = samplers.direction(0);
  return cosine_direction(sp.shading_normal, t, b, u.x, u.y);
}

void Gatherer::resolve(const SurfacePoint& sp, std::uint32_t stream, std::span<const CachePage> pages,
                       KeptHit& kept) const {
  if (kept.kind != KeptHit::Kind::path) return;
  const KeptHit::RawHit h = kept.hit;
  const bool front = glm::dot(first_direction(sp, stream), surfaces_.face_normal(h.instance, h.triangle)) < 0.0f;
  CacheFootprint f;
  if (!front || !cache_.footprint(pages, h.instance, h.triangle, h.b1, h.b2, f)) return;
  const glm::vec3 rho = glm::clamp(surfaces_.albedo(h.instance, h.triangle, h.b1, h.b2), 0.0f, 1.0f);
  kept.footprint = f;
  kept.albedo = glm::u16vec3(glm::round(rho * 65535.0f));
  kept.kind = KeptHit::Kind::cache;
}

void Gatherer::bounce_kept(const SurfacePoint& sp, std::uint32_t stream, int pass, const KeptHit& kept,
                           std::span<const CachePage> previous, PointSamples& out, RayCount& rays) const {
  glm::vec3 value(0.0f);
  if (kept.kind == KeptHit::Kind::cache) {
    value = glm::vec3(kept.albedo) * (1.0f / 65535.0f) * LightmapCache::read(previous, kept.footprint);
  } else if (kept.kind == KeptHit::Kind::path) {
    Hit hit;
    hit.instance = kept.hit.instance;
    hit.triangle = kept.hit.triangle;
    hit.b1 = kept.hit.b1;
    hit.b2 = kept.hit.b2;
    value = continue_path(hit, first_direction(sp, stream), sampling::hash_combine(stream, std::uint32_t(pass)), 0,
                          previous, rays);
  }
  add_sample(out, value);
  if (options_.directional != Directional::none) out.moment += moment_of(value, first_direction(sp, stream));
}

glm::vec3 Gatherer::gathered(const Hit& hit, const glm::vec3& dir, std::uint32_t pass_stream, std::uint32_t index,
                             std::span<const CachePage> previous, RayCount& rays) const {
  const bool front = glm::dot(dir, surfaces_.face_normal(hit.instance, hit.triangle)) < 0.0f;
  glm::vec3 e;
  if (front && cache_.lookup(previous, hit.instance, hit.triangle, hit.b1, hit.b2, e))
    return surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2) * e;
  return continue_path(hit, dir, pass_stream, index, previous, rays);
}

glm::vec3 Gatherer::continue_path(const Hit& first_hit, const glm::vec3& first_dir, std::uint32_t stream,
                                  std::uint32_t index, std::span<const CachePage> previous, RayCount& rays) const {
  const int max_vertices = options_.bounces < 0 ? kMaxVertices : std::max(1, options_.bounces);
  std::vector<ShadowRay>& shadow = scratch().shadow;
  glm::vec3 out(0.0f), beta(1.0f), dir = first_dir;
  Hit hit = first_hit;
  SurfacePoint sp;
  for (int vertex = 1;; ++vertex) {
    // Reflect at the hit, on the side the ray arrived from: β × ρ/π × E there, seen with weight π.
    const glm::vec3 rho = surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2);
    if (rho.x <= 0.0f && rho.y <= 0.0f && rho.z <= 0.0f) break;
    const bool front = glm::dot(dir, surfaces_.face_normal(hit.instance, hit.triangle)) < 0.0f;
    surfaces_.point(hit.instance, hit.triangle, hit.b1, hit.b2, !front, sp);
    beta *= rho;
    const VertexSamplers samplers(options_.seed, stream, std::uint32_t(vertex));
    shadow.clear();
    lights_.sample(sp, samplers, index, beta, 0, shadow);
    trace_shadow_rays(tracer_, shadow, &out, rays);
    if (vertex >= max_vertices) break;
    if (vertex >= 3) {
      const float survive = std::clamp(std::max(beta.x, std::max(beta.y, beta.z)), 0.05f, 0.95f);
      if (samplers.pick_and_roulette(index).y >= survive) break;
      beta /= survive;
    }
    const auto u = samplers.direction(index);
    dir = cosine_direction(sp.shading_normal, u.x, u.y);
    if (glm::dot(dir, sp.geometric_normal) <= 0.0f) break;
    const float pdf_bsdf = glm::dot(dir, sp.shading_normal) * kInvPi;
    ++rays.closest;
    if (!tracer_.intersect(offset_ray_origin(sp.position, sp.geometric_normal), dir, kInf, hit)) {
      const float pdf_env = lights_.environment_pdf(dir);
      out += beta * kPi * lights_.environment(dir) * (pdf_env > 0.0f ? power_heuristic(pdf_bsdf, pdf_env) : 1.0f);
      break;
    }
    const glm::vec3 ng = surfaces_.face_normal(hit.instance, hit.triangle);
    const bool next_front = glm::dot(dir, ng) < 0.0f;
    if (surfaces_.emits(hit.instance)) {
      const glm::vec3 le = surfaces_.emission(hit.instance, hit.triangle, hit.b1, hit.b2, next_front);
      const float pdf_light = lights_.emissive_pdf(hit.instance, hit.triangle, hit.t, std::fabs(glm::dot(dir, ng)));
      out += beta * kPi * le * (pdf_light > 0.0f ? power_heuristic(pdf_bsdf, pdf_light) : 1.0f);
    }
    glm::vec3 e;
    if (next_front && cache_.lookup(previous, hit.instance, hit.triangle, hit.b1, hit.b2, e)) {
      out += beta * surfaces_.albedo(hit.instance, hit.triangle, hit.b1, hit.b2) * e;
      break;
    }
  }
  return out;
}

}  // namespace kiln::bake::detail
