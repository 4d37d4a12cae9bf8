// Private to kiln::bake: the previous pass's lightmaps, read where a gather ray hits a lightmapped surface.
//
// A hit on the front face of a lightmapped triangle reads E bilinearly at its TEXCOORD_1, as an engine
// reads the page, over the texels of the triangle's own chart that hold a baked value (valid texels that
// do not span geometry: Page::region; the weights are renormalized over them). A hit with no such texel under it (an
// invalid texel, a back face, a surface without a lightmap) is not in the cache, and the ray's path goes on.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/bake/bake.h"

namespace kiln::bake::detail {

// E per texel of one page, and which texels hold it.
struct CachePage {
  int width = 0, height = 0;
  std::vector<glm::vec3> irradiance;  // width × height
  const std::vector<std::int32_t>* chart = nullptr;
  const std::vector<std::int32_t>* region = nullptr;  // texels of no region (spanning a wall) are not read
};

class LightmapCache {
 public:
  LightmapCache(const atlas::Atlas& atlas, std::span<const std::size_t> instance_of_mesh, std::size_t instance_count);

  // Whether the instance has a lightmap at all.
  bool lightmapped(std::uint32_t instance) const { return mesh_of_instance_[instance] >= 0; }

  // E at barycentrics (b1, b2) of the triangle, from `pages`; false when no valid texel of its chart
  // lies under the bilinear footprint.
  bool lookup(std::span<const CachePage> pages, std::uint32_t instance, std::uint32_t triangle, float b1, float b2,
              glm::vec3& irradiance) const;

 private:
  struct Corners {
    glm::vec2 uv[3];  // texel space
    std::int32_t chart;
  };
  std::vector<int> mesh_of_instance_;  // -1: not lightmapped
  std::vector<int> page_of_mesh_;
  std::vector<std::vector<Corners>> corners_;  // per mesh, per triangle
};

}  // namespace kiln::bake::detail
