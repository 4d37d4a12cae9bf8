// kiln/scene/stats.h — what `kiln info` reports about a scene: counts, emitters, bounds and mesh problems.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/scene/scene.h"

namespace kiln::scene {

struct InstanceStats {
  std::size_t triangles = 0;
  std::size_t vertices = 0;
  std::size_t degenerate_triangles = 0;  // repeated vertices or area below (1e-7 × scene size)²
  std::size_t non_manifold_edges = 0;    // edges (vertices welded by position) shared by 3+ triangles
  std::size_t emissive_triangles = 0;
  glm::dvec3 emitted_power{0.0};  // Σ π L A (× 2 when double-sided), linear RGB "watts"
  double area = 0.0;              // m²
};

struct SceneStats {
  std::vector<InstanceStats> instances;  // parallel to Scene::instances
  std::size_t triangles = 0;
  std::size_t lightmapped_instances = 0;
  std::size_t lightmapped_triangles = 0;
  std::size_t degenerate_triangles = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t emissive_triangles = 0;
  glm::dvec3 emitted_power{0.0};
  std::size_t instances_without_normals = 0;
  std::size_t instances_without_uv0 = 0;
  Bounds bounds;
  double max_abs_coordinate = 0.0;
  std::vector<Diagnostic> warnings;  // degenerate triangles, non-manifold edges, huge coordinates
};

// Coordinates beyond this many metres lose centimetre precision in float: `kiln info` warns.
inline constexpr double kHugeCoordinate = 1.0e5;

SceneStats compute_stats(const Scene& scene);

}  // namespace kiln::scene
