// The scene's triangles and materials as the integrator sees them (surface.h).
#include "surface.h"

#include <cmath>

namespace kiln::bake::detail {

SceneSurfaces::SceneSurfaces(const scene::Scene& scene) : scene_(scene) {
  triangles_.resize(scene.instances.size());
  shading_.resize(scene.instances.size());
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const auto& m = scene.materials[scene.instances[i].material];
    shading_[i] = {glm::clamp(glm::vec3(m.base_color) * (1.0f - m.metallic), glm::vec3(0.0f), glm::vec3(1.0f)),
                   m.base_color_texture.valid(), m.emits(), m.double_sided};
    any_emits_ = any_emits_ || m.emits();
  }
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const auto& inst = scene.instances[i];
    const std::size_t n = inst.triangle_count();
    triangles_[i].resize(n);
    for (std::size_t t = 0; t < n; ++t) {
      const std::uint32_t i0 = inst.indices[3 * t], i1 = inst.indices[3 * t + 1], i2 = inst.indices[3 * t + 2];
      const glm::dvec3 p0 = inst.positions[i0], p1 = inst.positions[i1], p2 = inst.positions[i2];
      const glm::dvec3 c = glm::cross(p1 - p0, p2 - p0);
      const double len = glm::length(c);
      PackedTriangle& pt = triangles_[i][t];
      pt.p0 = glm::vec3(p0);
      pt.e1 = glm::vec3(p1 - p0);
      pt.e2 = glm::vec3(p2 - p0);
      pt.area = float(0.5 * len);
      // A zero-area triangle gets a finite normal: it never receives texels, but rays may graze it.
      pt.face_normal = len > 0.0 && std::isfinite(len) ? glm::vec3(c / len) : glm::vec3(0.0f, 1.0f, 0.0f);
      if (inst.normals.empty()) {
        pt.n0 = pt.n1 = pt.n2 = pt.face_normal;
      } else {
        pt.n0 = inst.normals[i0];
        pt.n1 = inst.normals[i1];
        pt.n2 = inst.normals[i2];
      }
    }
  }
}

glm::uvec3 SceneSurfaces::triangle(std::uint32_t instance, std::uint32_t t) const {
  const auto& idx = scene_.instances[instance].indices;
  return {idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]};
}

glm::vec2 SceneSurfaces::texcoord(std::uint32_t instance, std::uint32_t t, float b1, float b2, int set) const {
  const auto& inst = scene_.instances[instance];
  if (set != 0 || inst.uv0.empty()) return glm::vec2(0.0f);  // the scene model keeps TEXCOORD_0 only
  const glm::uvec3 tri = triangle(instance, t);
  return (1.0f - b1 - b2) * inst.uv0[tri.x] + b1 * inst.uv0[tri.y] + b2 * inst.uv0[tri.z];
}

namespace {

int wrap(int i, int n, scene::WrapMode mode) {
  switch (mode) {
    case scene::WrapMode::clamp_to_edge: return i < 0 ? 0 : i >= n ? n - 1 : i;
    case scene::WrapMode::mirrored_repeat: {
      const int period = 2 * n;
      int m = ((i % period) + period) % period;
      return m < n ? m : period - 1 - m;
    }
    case scene::WrapMode::repeat: break;
  }
  return ((i % n) + n) % n;
}

}  // namespace

// Bilinear filtering with the sampler's wrap modes; texel centres at ((i + 0.5)/W, (j + 0.5)/H).
glm::vec4 SceneSurfaces::sample(const scene::TextureRef& ref, glm::vec2 uv) const {
  if (!ref.valid()) return glm::vec4(1.0f);
  const scene::Image& img = scene_.images[ref.image];
  if (img.texels.empty() || img.width <= 0 || img.height <= 0) return glm::vec4(1.0f);
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return glm::vec4(1.0f);
  // Keep coordinates in a range where the integer conversion below is exact.
  uv = glm::clamp(uv, glm::vec2(-1e6f), glm::vec2(1e6f));
  const float x = uv.x * img.width - 0.5f, y = uv.y * img.height - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int x0 = int(fx0), y0 = int(fy0);
  auto at = [&](int xi, int yi) {
    return img.texels[std::size_t(wrap(yi, img.height, ref.wrap_t)) * img.width + wrap(xi, img.width, ref.wrap_s)];
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

glm::vec3 SceneSurfaces::textured_albedo(std::uint32_t instance, std::uint32_t t, float b1, float b2) const {
  const auto& m = material(instance);
  glm::vec3 base = glm::vec3(m.base_color);
  if (m.base_color_texture.valid())
    base *= glm::vec3(sample(m.base_color_texture, texcoord(instance, t, b1, b2, m.base_color_texture.texcoord)));
  return glm::clamp(base * (1.0f - m.metallic), glm::vec3(0.0f), glm::vec3(1.0f));
}

glm::vec3 SceneSurfaces::emission(std::uint32_t instance, std::uint32_t t, float b1, float b2, bool front) const {
  const auto& m = material(instance);
  if (!m.emits() || (!front && !m.double_sided)) return glm::vec3(0.0f);
  glm::vec3 e = m.emissive;
  if (m.emissive_texture.valid())
    e *= glm::vec3(sample(m.emissive_texture, texcoord(instance, t, b1, b2, m.emissive_texture.texcoord)));
  return glm::max(e, glm::vec3(0.0f));
}

float SceneSurfaces::alpha(std::uint32_t instance, std::uint32_t t, float b1, float b2) const {
  const auto& m = material(instance);
  if (m.alpha_mode != scene::AlphaMode::mask) return 1.0f;
  float a = m.base_color.a;
  if (m.base_color_texture.valid())
    a *= sample(m.base_color_texture, texcoord(instance, t, b1, b2, m.base_color_texture.texcoord)).a;
  return a;
}

}  // namespace kiln::bake::detail
