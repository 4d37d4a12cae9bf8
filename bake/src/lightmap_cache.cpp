// The previous pass's lightmaps at a hit (lightmap_cache.h).
#include "lightmap_cache.h"

#include <algorithm>
#include <cmath>

namespace kiln::bake::detail {

LightmapCache::LightmapCache(const atlas::Atlas& atlas, std::span<const std::size_t> instance_of_mesh,
                             std::size_t instance_count)
    : mesh_of_instance_(instance_count, -1), page_of_mesh_(atlas.meshes.size()), corners_(atlas.meshes.size()) {
  const glm::vec2 size(float(atlas.width), float(atlas.height));
  for (std::size_t m = 0; m < atlas.meshes.size(); ++m) {
    const atlas::MeshAtlas& mesh = atlas.meshes[m];
    mesh_of_instance_[instance_of_mesh[m]] = int(m);
    page_of_mesh_[m] = mesh.page;
    auto& corners = corners_[m];
    corners.resize(mesh.indices.size() / 3);
    for (std::size_t t = 0; t < corners.size(); ++t) {
      for (int k = 0; k < 3; ++k) corners[t].uv[k] = mesh.uv[mesh.indices[3 * t + k]] * size;
      corners[t].chart = std::int32_t(mesh.chart[t]);
    }
  }
}

bool LightmapCache::lookup(std::span<const CachePage> pages, std::uint32_t instance, std::uint32_t triangle, float b1,
                           float b2, glm::vec3& irradiance) const {
  const int m = mesh_of_instance_[instance];
  if (m < 0 || triangle >= corners_[m].size()) return false;
  const Corners& c = corners_[m][triangle];
  const CachePage& page = pages[page_of_mesh_[m]];
  const glm::vec2 q = (1.0f - b1 - b2) * c.uv[0] + b1 * c.uv[1] + b2 * c.uv[2];
  const float x = q.x - 0.5f, y = q.y - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int x0 = int(fx0), y0 = int(fy0);
  glm::vec3 sum(0.0f);
  float total = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const int xi = std::clamp(x0 + (k & 1), 0, page.width - 1), yi = std::clamp(y0 + (k >> 1), 0, page.height - 1);
    const float w = ((k & 1) ? fx : 1.0f - fx) * ((k >> 1) ? fy : 1.0f - fy);
    const std::size_t i = std::size_t(yi) * std::size_t(page.width) + std::size_t(xi);
    if (w <= 0.0f || (*page.region)[i] < 0 || (*page.chart)[i] != c.chart) continue;
    sum += w * page.irradiance[i];
    total += w;
  }
  if (!(total > 1e-4f)) return false;
  irradiance = sum / total;
  return true;
}

}  // namespace kiln::bake::detail
