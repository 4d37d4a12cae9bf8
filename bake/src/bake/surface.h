// Private to kiln::bake: the scene's triangles as the integrator sees them — world-space geometry with
// unit face normals, and the materials evaluated at a hit (albedo, emission, alpha), textures included.
#pragma once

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

  // The full surface point at barycentrics (b1, b2).
  SurfacePoint point(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const;

  // Just the position (light sampling needs no shading normal).
  glm::vec3 position(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const {
    const PackedTriangle& pt = triangles_[instance][triangle];
    return pt.p0 + b1 * pt.e1 + b2 * pt.e2;
  }

  // Diffuse albedo baseColor × texture(TEXCOORD_n) × (1 − metallic) at a point.
  glm::vec3 albedo(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const;
  // Emitted radiance towards a direction on the `front` side (false: behind the CCW face).
  glm::vec3 emission(std::uint32_t instance, std::uint32_t triangle, float b1, float b2, bool front) const;
  // Alpha of a MASK material (factor × texture); 1 for other materials.
  float alpha(std::uint32_t instance, std::uint32_t triangle, float b1, float b2) const;
  bool alpha_tested(std::uint32_t instance) const {
    return material(instance).alpha_mode == scene::AlphaMode::mask;
  }

 private:
  glm::vec2 texcoord(std::uint32_t instance, std::uint32_t triangle, float b1, float b2, int set) const;
  glm::vec4 sample(const scene::TextureRef& ref, glm::vec2 uv) const;

  // Per triangle, what a hit needs, in one place (one or two cache lines instead of six scattered loads).
  struct PackedTriangle {
    glm::vec3 p0, e1, e2;        // p1 = p0 + e1, p2 = p0 + e2
    glm::vec3 n0, n1, n2;        // vertex normals (the face normal when the mesh has none)
    glm::vec3 face_normal;
    float area;
  };
  const scene::Scene& scene_;
  std::vector<std::vector<PackedTriangle>> triangles_;
};

}  // namespace kiln::bake::detail
