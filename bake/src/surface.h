// Private to kiln::bake: the scene's triangles as the integrator sees them — world-space geometry with
// unit face normals, and the materials evaluated at a hit (albedo, emission, alpha), textures included.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/scene/scene.h"

namespace kiln::bake::detail {

// A point on a triangle: barycentrics (b1, b2) weigh vertices 1 and 2 (Embree's u, v).
struct SurfacePoint {
  glm::vec3 position{0.0f};
  glm::vec3 geometric_normal{0.0f, 1.0f, 0.0f};  // unit, the CCW front side
  glm::vec3 shading_normal{0.0f, 1.0f, 0.0f};    // unit, interpolated vertex normals, on ng's side
  std::uint32_t instance = 0;
  std::uint32_t triangle = 0;
  float b1 = 0.0f, b2 = 0.0f;
};

class SceneSurfaces {
 public:
  explicit SceneSurfaces(const scene::Scene& scene);

  const scene::Scene& scene() const { return scene_; }
  std::size_t instance_count() const { return scene_.instances.size(); }
  const scene::Material& material(std::uint32_t instance) const {
    return scene_.materials[scene_.instances[instance].material];
  }
  glm::vec3 face_normal(std::uint32_t instance, std::uint32_t triangle) const {
    return triangles_[instance][triangle].face_normal;
  }
  float area(std::uint32_t instance, std::uint32_t triangle) const { return triangles_[instance][triangle].area; }
  glm::uvec3 triangle(std::uint32_t instance, std::uint32_t t) const;

  // The full surface point at barycentrics (b1, b2), on the front side, or on the back when `back`.
  // Written into `sp` (inline: returning it by value went through the stack and stalled the copy).
  void point(std::uint32_t instance, std::uint32_t triangle, float b1, float b2, bool back, SurfacePoint& sp) const {
    const PackedTriangle& pt = triangles_[instance][triangle];
    sp.instance = instance;
    sp.triangle = triangle;
    sp.b1 = b1;
    sp.b2 = b2;
    sp.position = pt.p0 + b1 * pt.e1 + b2 * pt.e2;
    const glm::vec3 ng = pt.face_normal;
    glm::vec3 ns = ng;
    glm::vec3 n = (1.0f - b1 - b2) * pt.n0 + b1 * pt.n1 + b2 * pt.n2;
    const float len2 = glm::dot(n, n);
    if (len2 > 1e-12f && std::isfinite(len2)) {
      n *= 1.0f / std::sqrt(len2);
      // A shading normal facing away from the face would light the wrong side: keep the geometric one.
      if (glm::dot(n, ng) > 0.0f) ns = n;
    }
    sp.geometric_normal = back ? -ng : ng;
    sp.shading_normal = back ? -ns : ns;
  }
  SurfacePoint point(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const {
    SurfacePoint sp;
    point(instance, triangle, b1, b2, false, sp);
    return sp;
  }

  // Just the position (light sampling needs no shading normal).
  glm::vec3 position(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const {
    const PackedTriangle& pt = triangles_[instance][triangle];
    return pt.p0 + b1 * pt.e1 + b2 * pt.e2;
  }

  // What a hit asks of its instance's material first, one small record per instance.
  bool emits(std::uint32_t instance) const { return shading_[instance].emits; }
  bool double_sided(std::uint32_t instance) const { return shading_[instance].double_sided; }
  bool any_emits() const { return any_emits_; }

  // Diffuse albedo baseColor × texture(TEXCOORD_n) × (1 − metallic) at a point.
  glm::vec3 albedo(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const {
    const InstanceShading& sh = shading_[instance];
    return sh.albedo_textured ? textured_albedo(instance, triangle, b1, b2) : sh.albedo;
  }
  // Emitted radiance towards a direction on the `front` side (false: behind the CCW face).
  glm::vec3 emission(std::uint32_t instance, std::uint32_t triangle, float b1, float b2, bool front) const;
  // Alpha of a MASK material (factor × texture); 1 for other materials.
  float alpha(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const;
  bool alpha_tested(std::uint32_t instance) const { return material(instance).alpha_mode == scene::AlphaMode::mask; }

 private:
  glm::vec3 textured_albedo(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const;
  glm::vec2 texcoord(std::uint32_t instance, std::uint32_t triangle, float b1, float b2, int set) const;
  glm::vec4 sample(const scene::TextureRef& ref, glm::vec2 uv) const;

  // Per triangle, what a hit needs, in one place (one or two cache lines instead of six scattered loads).
  struct PackedTriangle {
    glm::vec3 p0, e1, e2;  // p1 = p0 + e1, p2 = p0 + e2
    glm::vec3 n0, n1, n2;  // vertex normals (the face normal when the mesh has none)
    glm::vec3 face_normal;
    float area;
  };
  struct InstanceShading {
    glm::vec3 albedo;      // the untextured albedo (clamped to [0, 1])
    bool albedo_textured;  // a base colour texture: albedo varies over the surface
    bool emits, double_sided;
  };
  const scene::Scene& scene_;
  std::vector<std::vector<PackedTriangle>> triangles_;
  std::vector<InstanceShading> shading_;
  bool any_emits_ = false;
};

}  // namespace kiln::bake::detail
