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

// E per texel of one page, and which texels hold it: one load per texel a lookup reads.
struct CachePage {
  struct Texel {
    glm::vec3 irradiance{0.0f};
    std::int32_t chart = -1;  // −1: not read (no value, or the texel spans a wall: Page::region < 0)
  };
  int width = 0, height = 0;
  std::vector<Texel> texels;  // width × height
};

// Where a lookup reads, resolved once for a hit that is read again pass after pass: the texels
// (x0 + (k & 1), y0 + (k >> 1)) for the bits k of `taps`, with bilinear weights from (fx, fy).
struct CacheFootprint {
  std::uint16_t page = 0;
  std::int16_t x0 = 0, y0 = 0;
  std::uint8_t taps = 0;
  float fx = 0.0f, fy = 0.0f;
};

class LightmapCache {
 public:
  LightmapCache(const atlas::Atlas& atlas, std::span<const std::size_t> instance_of_mesh, std::size_t instance_count);

  // Whether the instance has a lightmap at all.
  bool lightmapped(std::uint32_t instance) const { return mesh_of_instance_[instance] >= 0; }

  // E at barycentrics (b1, b2) of the triangle, from `pages`; false when no valid texel of its chart
  // lies under the bilinear footprint.
  bool lookup(std::span<const CachePage> pages, std::uint32_t instance, std::uint32_t triangle, float b1, float b2,
              glm::vec3& irradiance) const {
    CacheFootprint f;
    if (!footprint(pages, instance, triangle, b1, b2, f)) return false;
    irradiance = read(pages, f);
    return true;
  }
  // The texels lookup() would read: false when there are none.
  bool footprint(std::span<const CachePage> pages, std::uint32_t instance, std::uint32_t triangle, float b1, float b2,
                 CacheFootprint& out) const;
  // E over a footprint's texels, with the weights renormalized over them.
  static glm::vec3 read(std::span<const CachePage> pages, const CacheFootprint& f);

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
