// Stage 4's emitters and their sampling (lights.h).
#include "lights.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

constexpr float kPi = std::numbers::pi_v<float>, kInvPi = std::numbers::inv_pi_v<float>;
// Shadow rays stop just short of the light so they do not hit the emitter itself.
constexpr float kShadowShorten = 1.0f - 1e-4f;

}  // namespace

AliasTable::AliasTable(const std::vector<double>& weights) {
  const std::size_t n = weights.size();
  std::vector<double> probability(n, 0.0);
  std::vector<std::uint32_t> alias(n, 0);
  pmf_.assign(n, 0.0);
  double total = 0;
  for (double w : weights) total += w;
  if (n == 0 || !(total > 0)) {
    pmf_.clear();
    return;
  }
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
    probability[s] = scaled[s];
    alias[s] = l;
    scaled[l] = scaled[l] + scaled[s] - 1.0;
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  for (std::uint32_t i : large) probability[i] = 1.0, alias[i] = i;
  for (std::uint32_t i : small) probability[i] = 1.0, alias[i] = i;  // round-off leftovers
  cells_.resize(n);
  for (std::size_t i = 0; i < n; ++i) cells_[i] = {probability[i] >= 1.0 ? 2.0f : float(probability[i]), alias[i]};
}

LightSet::LightSet(const SceneSurfaces& surfaces, const BakeOptions& options, std::vector<int> mixed_channel)
    : surfaces_(surfaces), options_(options), mixed_channel_(std::move(mixed_channel)) {
  for (const auto& l : surfaces.scene().lights) punctual_.push_back(&l);
  for (const auto& l : options.punctual_lights) punctual_.push_back(&l);
  sun_cos_max_ = std::cos(0.5f * options.sun_angle_degrees * kPi / 180.0f);
  sun_sin_max_ = std::sin(0.5f * options.sun_angle_degrees * kPi / 180.0f);
  // The frame of each directional light's cone of directions, once.
  auto add_frame = [&](const scene::Light& l) {
    std::array<glm::vec3, 2> f{glm::vec3(1, 0, 0), glm::vec3(0, 0, 1)};
    if (l.type == scene::LightType::directional) orthonormal_basis(-l.direction, f[0], f[1]);
    sun_frames_.push_back(f);
  };
  for (const scene::Light* l : punctual_) add_frame(*l);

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
      EmissiveTriangle et{};
      et.instance = i;
      et.triangle = t;
      et.p0 = surfaces.position(i, t, 0.0f, 0.0f);
      et.e1 = surfaces.position(i, t, 1.0f, 0.0f) - et.p0;
      et.e2 = surfaces.position(i, t, 0.0f, 1.0f) - et.p0;
      et.normal = surfaces.face_normal(i, t);
      et.textured = m.emissive_texture.valid();
      et.front = surfaces.emission(i, t, 0.0f, 0.0f, true);
      et.back = surfaces.emission(i, t, 0.0f, 0.0f, false);
      emissive_.push_back(et);
      weights.push_back(w);
    }
  }
  emissive_table_ = AliasTable(weights);
  for (std::size_t k = 0; k < emissive_.size(); ++k) {
    auto& row = emissive_pick_[emissive_[k].instance];
    if (row.empty()) row.assign(s.instances[emissive_[k].instance].triangle_count(), 0.0f);
    row[emissive_[k].triangle] = emissive_[k].pick_per_area =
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

void LightSet::sample(const SurfacePoint& sp, const VertexSamplers& samplers, std::uint32_t index,
                      const glm::vec3& weight, std::uint32_t slot, std::vector<ShadowRay>& out,
                      Punctual punctual) const {
  const Target target{weight, slot, out};
  if (punctual != Punctual::none) {
    // The sun's sample point is drawn only for a directional light that can reach the face.
    sampling::Point2 sun{0.5f, 0.5f};
    bool drawn = sun_cos_max_ >= 1.0f;  // no cone: the point is not used
    for (std::size_t k = 0; k < punctual_.size(); ++k) {
      const scene::Light& light = *punctual_[k];
      if (punctual == Punctual::baked && mixed_channel(k) >= 0) continue;
      if (light.type == scene::LightType::directional) {
        if (glm::dot(sp.geometric_normal, -light.direction) <= -sun_sin_max_) continue;
        if (!drawn) sun = samplers.sun(index), drawn = true;
      }
      sample_punctual(sp, light, sun_frames_[k].data(), sun.x, sun.y, target);
    }
  }
  if (has_emissive_triangles()) {
    const auto pick = samplers.pick_and_roulette(index);
    const auto point = samplers.emissive_point(index);
    sample_emissive(sp, pick.x, point.x, point.y, target);
  }
  for (std::size_t k = 0; k < options_.area_lights.size(); ++k) {
    const std::uint32_t slot_k = kSlotAreaLights + std::uint32_t(k % (kPairsPerVertex - kSlotAreaLights));
    const std::uint32_t stream = samplers.stream ^ std::uint32_t(k / (kPairsPerVertex - kSlotAreaLights));
    const auto u = sampling::Sampler2D(samplers.seed, stream, samplers.base + slot_k)(index);
    sample_area(sp, options_.area_lights[k], u.x, u.y, target);
  }
  if (environment_sampled_) {
    const auto u = samplers.environment(index);
    sample_environment(sp, u.x, u.y, target);
  }
}

glm::vec3 LightSet::estimate(const Tracer& tracer, const SurfacePoint& sp, const VertexSamplers& samplers,
                             std::uint32_t index, RayCount& rays) const {
  std::vector<ShadowRay> batch;
  sample(sp, samplers, index, glm::vec3(1.0f), 0, batch);
  glm::vec3 e(0.0f);
  trace_shadow_rays(tracer, batch, &e, rays);
  return e;
}

void LightSet::sample_punctual_all(const SurfacePoint& sp, const glm::vec3& weight, std::uint32_t slot,
                                   std::vector<ShadowRay>& out, Punctual punctual) const {
  const Target target{weight, slot, out};
  for (std::size_t k = 0; k < punctual_.size() && punctual != Punctual::none; ++k)
    if (punctual == Punctual::all || mixed_channel(k) < 0)
      sample_punctual(sp, *punctual_[k], nullptr, 0.5f, 0.5f, target);
}

void LightSet::sample_one(std::size_t k, const SurfacePoint& sp, float u1, float u2,
                          std::vector<ShadowRay>& out) const {
  const glm::vec3 one(1.0f);
  sample_punctual(sp, *punctual_[k], sun_frames_[k].data(), u1, u2, Target{one, 0, out});
}

bool light_reaches(const scene::Light& light, float sun_sin_max, const glm::vec3& position,
                   const glm::vec3& geometric_normal) {
  if (light.type == scene::LightType::directional) return glm::dot(geometric_normal, -light.direction) > -sun_sin_max;
  const glm::vec3 to = light.position - position;
  const float d = glm::length(to);
  if (!(d > 0.0f) || glm::dot(geometric_normal, to) <= 0.0f) return false;
  if (light.range > 0.0f && d >= light.range) return false;
  return light.type != scene::LightType::spot || glm::dot(light.direction, -to / d) > std::cos(light.outer_cone_angle);
}

void trace_shadow_rays(const Tracer& tracer, const std::vector<ShadowRay>& batch, glm::vec3* sums, RayCount& rays,
                       glm::mat3* moments) {
  rays.shadow += batch.size();
  for (const ShadowRay& r : batch)
    if (!tracer.occluded(r.origin, r.direction, r.t_max)) {
      sums[r.slot] += r.value;
      if (moments) moments[r.slot] += moment_of(r.value, r.direction);
    }
}

void LightSet::sample_punctual(const SurfacePoint& sp, const scene::Light& light, const glm::vec3* frame, float u1,
                               float u2, const Target& target) const {
  glm::vec3 wi;
  float distance = std::numeric_limits<float>::infinity();
  float scale = light.intensity;
  if (light.type == scene::LightType::directional) {
    wi = -light.direction;
    // No direction of the cone is above the face: nothing to sample.
    if (glm::dot(sp.geometric_normal, wi) <= -sun_sin_max_) return;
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
    if (!(d2 > 0.0f)) return;
    distance = std::sqrt(d2);
    wi = to * (1.0f / distance);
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
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f || !(scale > 0.0f)) return;
  target.push(offset_ray_origin(sp.position, sp.geometric_normal), wi, distance * kShadowShorten,
              light.color * (scale * cos_n));
}

void LightSet::sample_emissive(const SurfacePoint& sp, float pick, float u1, float u2, const Target& target) const {
  const EmissiveTriangle& et = emissive_[emissive_table_.sample(pick)];
  // Uniform point on the triangle: b1 = 1 − √u1 … (Shirley & Chiu's square-root mapping).
  const float su = std::sqrt(u1);
  const float b1 = su * (1.0f - u2), b2 = su * u2;
  const glm::vec3 light_position = et.p0 + b1 * et.e1 + b2 * et.e2;
  const glm::vec3 to = light_position - sp.position;
  const float d2 = glm::dot(to, to);
  if (!(d2 > 0.0f)) return;
  const glm::vec3 wi = to * (1.0f / std::sqrt(d2));
  const float cos_n = glm::dot(sp.shading_normal, wi);
  const float cos_l_signed = -glm::dot(et.normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f) return;
  const bool front = cos_l_signed > 0.0f;
  const glm::vec3 le = et.textured ? surfaces_.emission(et.instance, et.triangle, b1, b2, front)
                       : front     ? et.front
                                   : et.back;
  if (le.x <= 0.0f && le.y <= 0.0f && le.z <= 0.0f) return;
  const float cos_l = std::fabs(cos_l_signed);
  if (!(cos_l > 0.0f)) return;
  const float pdf = et.pick_per_area * d2 / cos_l;  // emissive_pdf's solid-angle pdf
  if (!(pdf > 0.0f) || !std::isfinite(pdf)) return;
  const glm::vec3 end = offset_ray_origin(light_position, front ? et.normal : -et.normal);
  const glm::vec3 origin = offset_ray_origin(sp.position, sp.geometric_normal);
  const glm::vec3 seg = end - origin;
  const float len2 = glm::dot(seg, seg);
  if (!(len2 > 0.0f)) return;
  const float inv_len = 1.0f / std::sqrt(len2);
  const float mis = power_heuristic(pdf, cos_n * kInvPi);
  target.push(origin, seg * inv_len, len2 * inv_len * kShadowShorten, le * (cos_n * mis / pdf));
}

void LightSet::sample_area(const SurfacePoint& sp, const AreaLight& light, float u1, float u2,
                           const Target& target) const {
  glm::vec3 wi;
  float distance, inv_pdf;  // solid-angle pdf
  if (light.type == AreaLightType::sphere) {
    const glm::vec3 to = light.position - sp.position;
    const float dc2 = glm::dot(to, to), r2 = light.radius * light.radius;
    if (!(dc2 > r2)) return;  // inside the sphere: no light reaches the surface from it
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
    if (!(d2 > 0.0f) || !(area > 0.0f)) return;
    distance = std::sqrt(d2);
    wi = to * (1.0f / distance);
    float cos_l = -glm::dot(n, wi);
    if (two_sided) cos_l = std::fabs(cos_l);
    if (cos_l <= 0.0f) return;
    inv_pdf = cos_l * area / d2;
  }
  const float cos_n = glm::dot(sp.shading_normal, wi);
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f || !(inv_pdf > 0.0f)) return;
  target.push(offset_ray_origin(sp.position, sp.geometric_normal), wi, distance * kShadowShorten,
              light.radiance * (cos_n * inv_pdf));
}

void LightSet::sample_environment(const SurfacePoint& sp, float u1, float u2, const Target& target) const {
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
  if (cos_n <= 0.0f || glm::dot(sp.geometric_normal, wi) <= 0.0f) return;
  const float pdf = environment_pdf(wi);
  if (!(pdf > 0.0f) || !std::isfinite(pdf)) return;
  target.push(offset_ray_origin(sp.position, sp.geometric_normal), wi, std::numeric_limits<float>::infinity(),
              environment(wi) * (cos_n * power_heuristic(pdf, cos_n * kInvPi) / pdf));
}

}  // namespace kiln::bake::detail
