// Scene statistics for `kiln info`: per-instance counts, emitted power, degenerate triangles and
// non-manifold edges (vertices welded by exact position, as the atlas will see them).
#include "kiln/scene/stats.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace kiln::scene {

namespace {

struct PositionHash {
  std::size_t operator()(const glm::vec3& p) const {
    std::size_t h = std::hash<float>()(p.x);
    h ^= std::hash<float>()(p.y) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h ^= std::hash<float>()(p.z) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
};

glm::dvec3 mean_texel(const Image& image) {
  glm::dvec3 sum(0.0);
  for (const auto& t : image.texels) sum += glm::dvec3(t);
  return image.texels.empty() ? glm::dvec3(1.0) : sum / double(image.texels.size());
}

}  // namespace

SceneStats compute_stats(const Scene& scene) {
  SceneStats s;
  s.bounds = scene.bounds();
  const double size = glm::length(s.bounds.size());
  const double min_area = (1e-7 * size) * (1e-7 * size);

  for (const auto& inst : scene.instances) {
    InstanceStats is;
    is.triangles = inst.triangle_count();
    is.vertices = inst.positions.size();
    const Material& mat = scene.materials[inst.material];
    glm::dvec3 radiance = glm::dvec3(mat.emissive);
    if (mat.emissive_texture.valid()) radiance *= mean_texel(scene.images[mat.emissive_texture.image]);
    const bool emits = radiance.x > 0.0 || radiance.y > 0.0 || radiance.z > 0.0;

    std::unordered_map<glm::vec3, std::uint32_t, PositionHash> weld;
    std::vector<std::uint32_t> welded(inst.positions.size());
    for (std::size_t v = 0; v < inst.positions.size(); ++v) {
      welded[v] = weld.try_emplace(inst.positions[v], std::uint32_t(weld.size())).first->second;
    }
    std::unordered_map<std::uint64_t, std::uint32_t> edge_use;
    for (std::size_t t = 0; t < is.triangles; ++t) {
      std::uint32_t i[3] = {inst.indices[3 * t], inst.indices[3 * t + 1], inst.indices[3 * t + 2]};
      glm::dvec3 a(inst.positions[i[0]]), b(inst.positions[i[1]]), c(inst.positions[i[2]]);
      double area = 0.5 * glm::length(glm::cross(b - a, c - a));
      std::uint32_t w[3] = {welded[i[0]], welded[i[1]], welded[i[2]]};
      if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || !(area > min_area)) {
        ++is.degenerate_triangles;
        continue;
      }
      is.area += area;
      if (emits) {
        ++is.emissive_triangles;
        is.emitted_power += M_PI * radiance * area * (mat.double_sided ? 2.0 : 1.0);
      }
      for (int e = 0; e < 3; ++e) {
        std::uint64_t lo = std::min(w[e], w[(e + 1) % 3]), hi = std::max(w[e], w[(e + 1) % 3]);
        ++edge_use[(hi << 32) | lo];
      }
    }
    for (const auto& [edge, uses] : edge_use) is.non_manifold_edges += uses > 2 ? 1 : 0;
    for (const auto& p : inst.positions) {
      s.max_abs_coordinate =
          std::max({s.max_abs_coordinate, double(std::abs(p.x)), double(std::abs(p.y)), double(std::abs(p.z))});
    }

    s.triangles += is.triangles;
    if (inst.lightmapped) {
      ++s.lightmapped_instances;
      s.lightmapped_triangles += is.triangles;
    }
    s.degenerate_triangles += is.degenerate_triangles;
    s.non_manifold_edges += is.non_manifold_edges;
    s.emissive_triangles += is.emissive_triangles;
    s.emitted_power += is.emitted_power;
    s.instances_without_normals += inst.normals.empty() ? 1 : 0;
    s.instances_without_uv0 += inst.uv0.empty() ? 1 : 0;
    s.instances.push_back(is);
  }

  if (s.degenerate_triangles > 0) {
    s.warnings.push_back({"degenerate_triangles", std::to_string(s.degenerate_triangles) +
                                                      " degenerate triangles (zero area or repeated vertices)"});
  }
  if (s.non_manifold_edges > 0) {
    s.warnings.push_back({"non_manifold_edges", std::to_string(s.non_manifold_edges) +
                                                    " non-manifold edges (shared by three or more triangles)"});
  }
  if (s.max_abs_coordinate > kHugeCoordinate) {
    s.warnings.push_back({"huge_coordinates", "coordinates reach " + std::to_string(s.max_abs_coordinate) +
                                                  " m; float precision there is coarser than a centimetre"});
  }
  return s;
}

}  // namespace kiln::scene
