// Private to kiln::bake: stage 2, texel rasterization of the atlas pages.
//
// A texel is covered when a chart triangle overlaps its square with positive area (conservative: border
// texels count). Each covered texel gets `texel_samples` surface points: stratified points in the square
// (scrambled Sobol; the centre when there is one point); a point that falls outside every triangle piece
// in the texel is moved to the nearest point of those pieces, so no sample lies off the surface. The first
// point of each texel is the one whose sample lay nearest the texel's centre.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "kiln/atlas/atlas.h"
#include "surface.h"

namespace kiln::bake::detail {

struct PageTexels {
  int width = 0, height = 0;
  std::vector<std::uint32_t> texel;  // per covered texel: y * width + x, ascending
  std::vector<std::int32_t> chart;   // per covered texel: its chart in Atlas::charts
  std::vector<std::uint32_t> first;  // covered texel k owns points [first[k], first[k + 1])
  std::vector<SurfacePoint> points;
};

std::vector<PageTexels> rasterize_pages(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                                        std::span<const std::size_t> instance_of_mesh, int texel_samples,
                                        std::uint32_t seed);

}  // namespace kiln::bake::detail
