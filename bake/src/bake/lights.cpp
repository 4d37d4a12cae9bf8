// Stage 4's emitters and their sampling (lights.h).
#include "lights.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
// Shadow rays stop just short of the light so they do not hit the emitter itself.
constexpr float kShadowShorten = 1.0f - 1e-4f;

float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// Normal on the side of `direction`: the side a ray leaving the surface towards it starts from.
glm::vec3 facing(const glm::vec3& n, const glm::vec3& direction) { return glm::dot(n, direction) >= 0 ? n : -n; }

}  // namespace

namespace {

// sin and cos of θ ∈ [−π/4, π/4] by their Taylor series to θ⁹ and θ⁸ (errors below 4e-7 and 3e-8):
// the sampling hot path needs no more, and libm's sincosf was 4% of a bake.
void sincos_quarter(float t, float& s, float& c) {
  const float t2 = t * t;
  s = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
  c = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320))));
}

// (cos 2πu, sin 2πu) for u in [0, 1), branch-free: the quadrant's centre angle (q + ½)·π/2 from a table,
// plus θ ∈ [−π/4, π/4) by sincos_quarter.
glm::vec2 unit_circle(float u) {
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
glm::vec3 cone_direction(const glm::vec3& axis, const glm::vec3& t, const glm::vec3& b, float cos_max, float u1,
                         float u2) {
  const float cos_t = 1.0f - u1 * (1.0f - cos_max);
  const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
  const glm::vec2 phi = unit_circle(u2);
  return sin_t * phi.x * t + sin_t * phi.y * b + cos_t * axis;
}

}  // namespace

// Malley's method over Shirley & Chiu's concentric map of the square onto the disk, which keeps the
// stratification of the sample points.
glm::vec3 cosine_direction(const glm::vec3& n, float u1, float u2) {
  const float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
  // Branch-free (the two wedges differ in which of a, b is the radius): one division, selects instead of
  // jumps, which mispredicted on every other sample.
  const bool wide = std::fabs(a) > std::fabs(b);
  const float r = wide ? a : b, other = wide ? b : a;
  const float ratio = r != 0.0f ? other / r : 0.0f;
  float s, c;
  sincos_quarter(0.78539816f * ratio, s, c);
  const float x = r * (wide ? c : s), y = r * (wide ? s : c);
  glm::vec3 t, bt;
  orthonormal_basis(n, t, bt);
  const float z = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
  return x * t + y * bt + z * n;  // unit: t, bt, n are orthonormal
}

AliasTable::AliasTable(const std::vector<double>& weights) {
  const std::size_t n = weights.size();
  probability_.assign(n, 0.0);
  alias_.assign(n, 0);
  pmf_.assign(n, 0.0);
  double total = 0;
  for (double w : weights) total += w;
  if (n == 0 || !(total > 0)) return;
  std::vector<double> scaled(n);
  std::vector<std::uint32_t> small, large;
  for (std::size_t i = 0; i < n; ++i) {
    pmf_[i] = weights[i] / total;
    scaled[i] = pmf_[i] * double(n);
    (scaled[i] < 1.0 ? small : large).push_back(std::uint32_t(i));
  }
  while (!small.empty() && !large.empty()) {
    const std::uint32_t s = small.back(), l = large.back();
    small.pop_back();
    probability_[s] = scaled[s];
    alias_[s] = l;
    scaled[l] = scaled[l] + scaled[s] - 1.0;
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  for (std::uint32_t i : large) probability_[i] = 1.0, alias_[i] = i;
  for (std::uint32_t i : small) probability_[i] = 1.0, alias_[i] = i;  // round-off leftovers
}

std::size_t AliasTable::sample(float u, float& remapped) const {
  const double x = double(u) * double(probability_.size());
  const std::size_t i = std::min(std::size_t(x), probability_.size() - 1);
  const double frac = x - double(i);
  if (frac < probability_[i]) {
    remapped = float(std::min(frac / probability_[i], 0.99999994));
    return i;
  }
  remapped = float(std::min((frac - probability_[i]) / (1.0 - probability_[i]), 0.99999994));
  return alias_[i];
}

LightSet::LightSet(const SceneSurfaces& surfaces, const BakeOptions& options)
    : surfaces_(surfaces), options_(options) {
  sun_cos_max_ = std::cos(0.5f * options.sun_angle_degrees * kPi / 180.0f);
  // The frame of each directional light's cone of directions, once.
  auto add_frame = [&](const scene::Light& l) {
    std::array<glm::vec3, 2> f{glm::vec3(1, 0, 0), glm::vec3(0, 0, 1)};
    if (l.type == scene::LightType::directional) orthonormal_basis(-l.direction, f[0], f[1]);
    sun_frames_.push_back(f);
  };
  for (const auto& l : surfaces.scene().lights) add_frame(l);
  for (const auto& l : options.punctual_lights) add_frame(l);

  // Emissive triangles, weighted by power: area × luminance of the emission (textures averaged at the
  // corners and centre) × the sides that emit.
  const scene::Scene& s = surfaces.scene();
  emissive_pick_.resize(s.instances.size());
  std::vector<double> weights;
  for (std::uint32_t i = 0; i < s.instances.size(); ++i) {
    const auto& m = surfaces.material(i);
    if (!m.emits()) continue;
    const std::size_t n = s.instances[i].triangle_count();
    for (std::uint32_t t = 0; t < n; ++t) {
      const float area = surfaces.area(i, t);
      if (!(area > 0.0f)) continue;
      glm::vec3 e(0.0f);
      const float bary[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1.0f / 3, 1.0f / 3}};
      for (const auto& b : bary) e += 0.25f * surfaces.emission(i, t, b[0], b[1], true);
      const double w = double(area) * luminance(e) * (m.double_sided ? 2.0 : 1.0);
      if (!(w > 0.0)) continue;
      emissive_.push_back({i, t});
      weights.push_back(w);
    }
  }
  emissive_table_ = AliasTable(weights);
  for (std::size_t k = 0; k < emissive_.size(); ++k) {
    auto& row = emissive_pick_[emissive_[k].instance];
    if (row.empty()) row.assign(s.instances[emissive_[k].instance].triangle_count(), 0.0f);
    row[emissive_[k].triangle] =
        float(emissive_table_.pdf(k) / double(surfaces.area(emissive_[k].instance, emissive_[k].triangle)));
  }

  const float rot = options.environment_rotation_degrees * kPi / 180.0f;
  rotation_cos_ = std::cos(rot);
  rotation_sin_ = std::sin(rot);
  if (const auto& env = options.environment; env && env->width > 0 && env->height > 0) {
    const int W = env->width, H = env->height;
    column_cdf_.assign(std::size_t(H) * (W + 1), 0.0f);
    row_cdf_.assign(H + 1, 0.0f);
    texel_pdf_uv_.assign(std::size_t(W) * H, 0.0f);
    std::vector<double> row_weight(H, 0.0);
    double total = 0;
    for (int y = 0; y < H; ++y) {
      // ∝ solid angle: cos θ₀ − cos θ₁ of the row.
      const double solid = std::cos(std::numbers::pi * y / H) - std::cos(std::numbers::pi * (y + 1) / H);
      double acc = 0;
      float* cdf = &column_cdf_[std::size_t(y) * (W + 1)];
      for (int x = 0; x < W; ++x) {
        const double w = double(std::max(0.0f, luminance(env->at(x, y)))) * solid;
        texel_pdf_uv_[std::size_t(y) * W + x] = float(w);
        acc += w;
        cdf[x + 1] = float(acc);
      }
      for (int x = 1; x <= W; ++x) cdf[x] = acc > 0 ? float(cdf[x] / acc) : float(x) / W;
      row_weight[y] = acc;
      total += acc;
    }
    if (total > 0) {
      environment_sampled_ = true;
      double acc = 0;
      for (int y = 0; y < H; ++y) {
        acc += row_weight[y];
        row_cdf_[y + 1] = float(acc / total);
      }
      row_cdf_[H] = 1.0f;
      for (float& p : texel_pdf_uv_) p = float(double(p) / total * double(W) * double(H));
    }
  }
}

glm::vec3 LightSet::to_map(const glm::vec3& w) const {
  return {rotation_cos_ * w.x - rotation_sin_ * w.z, w.y, rotation_sin_ * w.x + rotation_cos_ * w.z};
}
glm::vec3 LightSet::from_map(const glm::vec3& m) const {
  return {rotation_cos_ * m.x + rotation_sin_ * m.z, m.y, -rotation_sin_ * m.x + rotation_cos_ * m.z};
}

glm::vec3 LightSet::environment(const glm::vec3& direction) const {
  const auto& env = options_.environment;
  if (!env || env->width <= 0) return options_.sky;
  const glm::vec2 uv = probes::direction_to_equirect(to_map(direction));
  const int x = std::clamp(int(uv.x * env->width), 0, env->width - 1);
  const int y = std::clamp(int(uv.y * env->height), 0, env->height - 1);
  return env->at(x, y) * options_.environment_intensity;
}

float LightSet::environment_pdf(const glm::vec3& direction) const {
  if (!environment_sampled_) return 0.0f;
  const auto& env = *options_.environment;
  const glm::vec3 d = to_map(direction);
  const glm::vec2 uv = probes::direction_to_equirect(d);
  const int x = std::clamp(int(uv.x * env.width), 0, env.width - 1);
  const int y = std::clamp(int(uv.y * env.height), 0, env.height - 1);
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - d.y * d.y));
  if (sin_theta <= 1e-7f) return 0.0f;
  return texel_pdf_uv_[std::size_t(y) * env.width + x] / (2.0f * kPi * kPi * sin_theta);
}

float LightSet::emissive_pdf(std::uint32_t instance, std::uint32_t triangle, float distance, float cos_light) const {
  const auto& row = emissive_pick_[instance];
  if (row.empty() || cos_light <= 0.0f) return 0.0f;
  return row[triangle] * distance * distance / cos_light;
}

glm::vec3 LightSet::estimate(const Tracer& tracer, const SurfacePoint& sp, const VertexSamplers& samplers,
                             std::uint32_t index, RayCount& rays, bool punctual) const {
  glm::vec3 e(0.0f);
  const scene::Scene& s = surfaces_.scene();
  if (punctual && (!s.lights.empty() || !options_.punctual_lights.empty())) {
    const auto sun = samplers.sun(index);
    std::size_t k = 0;
    for (const auto& light : s.lights) e += estimate_punctual(tracer, sp, light, sun_frames_[k++].data(), sun.x, sun.y, rays);
    for (const auto& light : options_.punctual_lights)
      e += estimate_punctual(tracer, sp, light, sun_frames_[k++].data(), sun.x, sun.y, rays);
  }
  if (has_emissive_triangles()) {
    const auto pick = samplers.pick_and_roulette(index);
    const auto point = samplers.emissive_point(index);
    e += estimate_emissive(tracer, sp, pick.x, point.x, point.y, rays);
  }
  for (std::size_t k = 0; k < options_.area_lights.size(); ++k) {
    const std::uint32_t slot = kSlotAreaLights + std::uint32_t(k % (kPairsPerVertex - kSlotAreaLights));
    const std::uint32_t stream = samplers.stream ^ std::uint32_t(k / (kPairsPerVertex - kSlotAreaLights));
    const auto u = sampling::Sampler2D(samplers.seed, stream, samplers.base + slot)(index);
    e += estimate_area(tracer, sp, options_.area_lights[k], u.x, u.y, rays);
  }
  if (environment_sampled_) {
    const auto u = samplers.environment(index);
    e += estimate_environment(tracer, sp, u.x, u.y, rays);
  }
  return e;
}

glm::vec3 LightSet::estimate_punctual_all(const Tracer& tracer, const SurfacePoint& sp, RayCount& rays) const {
  glm::vec3 e(0.0f);
  for (const auto& light : surfaces_.scene().lights) e += estimate_punctual(tracer, sp, light, nullptr, 0.5f, 0.5f, rays);
  for (const auto& light : options_.punctual_lights) e += estimate_punctual(tracer, sp, light, nullptr, 0.5f, 0.5f, rays);
  return e;
}

glm::vec3 LightSet::estimate_punctual(const Tracer& tracer, const SurfacePoint& sp, const scene::Light& light,
                                      const glm::vec3* frame,
                                      float u1, float u2, RayCount& rays) const {
  glm::vec3 wi;
  float distance = std::numeric_limits<float>::infinity();
  float scale = light.intensity;
  if (light.type == scene::LightType::directional) {
    wi = -light.direction;
    if (sun_cos_max_ < 1.0f) {  // uniform in the sun's cone of directions
      glm::vec3 t, b;
      if (frame) {
        t = frame[0];
        b = frame[1];
      } else {
        orthonormal_basis(wi, t, b);
      }
      wi = cone_direction(wi, t, b, sun_cos_max_, u1, u2);
    }
  } else {
    const glm::vec3 to = light.position - sp.position;
    const float d2 = glm::dot(to, to);
    if (!(d2 > 0.0f)) return glm::vec3(0.0f);
    distance = std::sqrt(d2);
    wi = to / distance;
    scale /= d2;
    if (light.range > 0.0f) {  // glTF's recommended window: clamp(1 − (d/range)⁴, 0, 1)
      const float r = distance / light.range;
      scale *= std::clamp(1.0f - r * r * r * r, 0.0f, 1.0f);
    }
    if (light.type == scene::LightType::spot) {  // glTF's smooth falloff between the cone angles
      const float cos_outer = std::cos(light.outer_cone_angle), cos_inner = std::cos(light.inner_cone_angle);
      const float angle_scale = 1.0f / std::max(0.001f, cos_inner - cos_outer);
      const float a = std::clamp((glm::dot(light.direction, -wi) - cos_outer) * angle_scale, 0.0f, 1.0f);
      scale *= a * a;
    }
  }
  const float cos_n = glm::dot(sp.shading_normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f || !(scale > 0.0f)) return glm::vec3(0.0f);
  ++rays.shadow;
  if (tracer.occluded(offset_ray_origin(sp.position, sp.geometric_normal), wi, distance * kShadowShorten))
    return glm::vec3(0.0f);
  return light.color * (scale * cos_n);
}

glm::vec3 LightSet::estimate_emissive(const Tracer& tracer, const SurfacePoint& sp, float pick, float u1, float u2,
                                      RayCount& rays) const {
  float unused;
  const EmissiveTriangle& et = emissive_[emissive_table_.sample(pick, unused)];
  // Uniform point on the triangle: b1 = 1 − √u1 … (Shirley & Chiu's square-root mapping).
  const float su = std::sqrt(u1);
  const float b1 = su * (1.0f - u2), b2 = su * u2;
  const glm::vec3 light_position = surfaces_.position(et.instance, et.triangle, b1, b2);
  const glm::vec3 light_normal = surfaces_.face_normal(et.instance, et.triangle);
  const glm::vec3 to = light_position - sp.position;
  const float d2 = glm::dot(to, to);
  if (!(d2 > 0.0f)) return glm::vec3(0.0f);
  const float d = std::sqrt(d2);
  const glm::vec3 wi = to / d;
  const float cos_n = glm::dot(sp.shading_normal, wi);
  const float cos_l_signed = -glm::dot(light_normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f) return glm::vec3(0.0f);
  const glm::vec3 le = surfaces_.emission(et.instance, et.triangle, b1, b2, cos_l_signed > 0.0f);
  if (le.x <= 0.0f && le.y <= 0.0f && le.z <= 0.0f) return glm::vec3(0.0f);
  const float cos_l = std::fabs(cos_l_signed);
  const float pdf = emissive_pdf(et.instance, et.triangle, d, cos_l);
  if (!(pdf > 0.0f) || !std::isfinite(pdf)) return glm::vec3(0.0f);
  ++rays.shadow;
  const glm::vec3 target = offset_ray_origin(light_position, facing(light_normal, -wi));
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  const glm::vec3 seg = target - origin;
  const float len = glm::length(seg);
  if (!(len > 0.0f) || tracer.occluded(origin, seg / len, len * kShadowShorten)) return glm::vec3(0.0f);
  const float weight = power_heuristic(pdf, cos_n / kPi);
  return le * (cos_n * weight / pdf);
}

glm::vec3 LightSet::estimate_area(const Tracer& tracer, const SurfacePoint& sp, const AreaLight& light, float u1,
                                  float u2, RayCount& rays) const {
  glm::vec3 wi;
  float distance, inv_pdf;  // solid-angle pdf
  if (light.type == AreaLightType::sphere) {
    const glm::vec3 to = light.position - sp.position;
    const float dc2 = glm::dot(to, to), r2 = light.radius * light.radius;
    if (!(dc2 > r2)) return glm::vec3(0.0f);  // inside the sphere: no light reaches the surface from it
    const float dc = std::sqrt(dc2);
    const glm::vec3 axis = to / dc;
    const float cos_max = std::sqrt(std::max(0.0f, 1.0f - r2 / dc2));
    glm::vec3 t, b;
    orthonormal_basis(axis, t, b);
    wi = cone_direction(axis, t, b, cos_max, u1, u2);
    // Distance to the near side of the sphere along wi.
    const float proj = glm::dot(to, wi);
    distance = proj - std::sqrt(std::max(0.0f, proj * proj - (dc2 - r2)));
    inv_pdf = 2.0f * kPi * (1.0f - cos_max);
  } else {
    glm::vec3 p, n;
    float area;
    bool two_sided = light.two_sided;
    if (light.type == AreaLightType::rectangle) {
      p = light.position + (u1 - 0.5f) * light.edge_u + (u2 - 0.5f) * light.edge_v;
      const glm::vec3 c = glm::cross(light.edge_u, light.edge_v);
      area = glm::length(c);
      n = c / area;
    } else if (light.type == AreaLightType::disk) {
      glm::vec3 t, b;
      n = light.normal;
      orthonormal_basis(n, t, b);
      const float r = light.radius * std::sqrt(u1);
      const glm::vec2 phi = unit_circle(u2);
      p = light.position + r * phi.x * t + r * phi.y * b;
      area = kPi * light.radius * light.radius;
    } else {  // tube: a capsule around the segment position → end
      const glm::vec3 axis_v = light.end - light.position;
      const float h = glm::length(axis_v);
      const glm::vec3 axis = h > 0 ? axis_v / h : glm::vec3(0, 1, 0);
      const float r = light.radius;
      const float side = 2.0f * kPi * r * h, caps = 4.0f * kPi * r * r;
      area = side + caps;
      two_sided = false;
      glm::vec3 t, b;
      orthonormal_basis(axis, t, b);
      const float pick = u1 * area;
      if (pick < side) {  // the cylinder
        const float along = pick / side;
        const glm::vec2 phi = unit_circle(u2);
        n = phi.x * t + phi.y * b;
        p = light.position + along * h * axis + r * n;
      } else {  // a hemisphere cap at either end, uniform on the sphere and folded outwards
        const float w = (pick - side) / caps;  // [0, 1)
        const float z = 1.0f - 2.0f * w;
        const glm::vec2 phi = unit_circle(u2);
        const float s_ = std::sqrt(std::max(0.0f, 1.0f - z * z));
        n = s_ * phi.x * t + s_ * phi.y * b + z * axis;
        const glm::vec3 centre = z >= 0 ? light.end : light.position;
        p = centre + r * n;
      }
    }
    const glm::vec3 to = p - sp.position;
    const float d2 = glm::dot(to, to);
    if (!(d2 > 0.0f) || !(area > 0.0f)) return glm::vec3(0.0f);
    distance = std::sqrt(d2);
    wi = to / distance;
    float cos_l = -glm::dot(n, wi);
    if (two_sided) cos_l = std::fabs(cos_l);
    if (cos_l <= 0.0f) return glm::vec3(0.0f);
    inv_pdf = cos_l * area / d2;
  }
  const float cos_n = glm::dot(sp.shading_normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f || !(inv_pdf > 0.0f)) return glm::vec3(0.0f);
  ++rays.shadow;
  if (tracer.occluded(offset_ray_origin(sp.position, sp.geometric_normal), wi, distance * kShadowShorten))
    return glm::vec3(0.0f);
  return light.radiance * (cos_n * inv_pdf);
}

glm::vec3 LightSet::estimate_environment(const Tracer& tracer, const SurfacePoint& sp, float u1, float u2,
                                         RayCount& rays) const {
  const auto& env = *options_.environment;
  const int W = env.width, H = env.height;
  const int y = int(std::upper_bound(row_cdf_.begin() + 1, row_cdf_.end(), u1) - row_cdf_.begin()) - 1;
  const int row = std::clamp(y, 0, H - 1);
  const float* cdf = &column_cdf_[std::size_t(row) * (W + 1)];
  const int x = std::clamp(int(std::upper_bound(cdf + 1, cdf + W + 1, u2) - cdf) - 1, 0, W - 1);
  // Uniform inside the texel: reuse what is left of u1 and u2.
  const float fy = (u1 - row_cdf_[row]) / std::max(1e-12f, row_cdf_[row + 1] - row_cdf_[row]);
  const float fx = (u2 - cdf[x]) / std::max(1e-12f, cdf[x + 1] - cdf[x]);
  const glm::vec2 uv = {(x + std::clamp(fx, 0.0f, 0.9999f)) / W, (row + std::clamp(fy, 0.0f, 0.9999f)) / H};
  const glm::vec3 wi = from_map(probes::equirect_to_direction(uv));
  const float cos_n = glm::dot(sp.shading_normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f) return glm::vec3(0.0f);
  const float pdf = environment_pdf(wi);
  if (!(pdf > 0.0f) || !std::isfinite(pdf)) return glm::vec3(0.0f);
  ++rays.shadow;
  if (tracer.occluded(offset_ray_origin(sp.position, sp.geometric_normal), wi, std::numeric_limits<float>::infinity()))
    return glm::vec3(0.0f);
  return environment(wi) * (cos_n * power_heuristic(pdf, cos_n / kPi) / pdf);
}

}  // namespace kiln::bake::detail
