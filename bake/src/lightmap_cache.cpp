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

bool LightmapCache::footprint(std::span<const CachePage> pages, std::uint32_t instance, std::uint32_t triangle,
                              float b1, float b2, CacheFootprint& out) const {
  const int m = mesh_of_instance_[instance];
  if (m < 0 || triangle >= corners_[m].size()) return false;
  const Corners& c = corners_[m][triangle];
  const CachePage& page = pages[page_of_mesh_[m]];
  const glm::vec2 q = (1.0f - b1 - b2) * c.uv[0] + b1 * c.uv[1] + b2 * c.uv[2];
  const float x = q.x - 0.5f, y = q.y - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  out.page = std::uint16_t(page_of_mesh_[m]);
  out.x0 = std::int16_t(std::clamp(int(fx0), -1, page.width - 1));
  out.y0 = std::int16_t(std::clamp(int(fy0), -1, page.height - 1));
  out.fx = x - fx0;
  out.fy = y - fy0;
  out.taps = 0;
  float total = 0.0f;
  for (int k = 0; k < 4; ++k) {
    const int xi = out.x0 + (k & 1), yi = out.y0 + (k >> 1);
    if (xi < 0 || yi < 0 || xi >= page.width || yi >= page.height) continue;
    const float w = ((k & 1) ? out.fx : 1.0f - out.fx) * ((k >> 1) ? out.fy : 1.0f - out.fy);
    if (w <= 0.0f || page.texels[std::size_t(yi) * std::size_t(page.width) + std::size_t(xi)].chart != c.chart) continue;
    out.taps |= std::uint8_t(1u << k);
    total += w;
  }
  return total > 1e-4f;
}

glm::vec3 LightmapCache::read(std::span<const CachePage> pages, const CacheFootprint& f) {
  const CachePage& page = pages[f.page];
  glm::vec3 sum(0.0f);
  float total = 0.0f;
  for (int k = 0; k < 4; ++k) {
    if (!(f.taps & (1u << k))) continue;
    const float w = ((k & 1) ? f.fx : 1.0f - f.fx) * ((k >> 1) ? f.fy : 1.0f - f.fy);
    const std::size_t i = std::size_t(f.y0 + (k >> 1)) * std::size_t(page.width) + std::size_t(f.x0 + (k & 1));
    sum += w * page.texels[i].irradiance;
    total += w;
  }
  return sum / total;
}

}  // namespace kiln::bake::detail
