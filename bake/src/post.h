// Private to kiln::bake: stages 5–7, the post passes over baked pages.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/bake/bake.h"
#include "raster.h"
#include "surface.h"

namespace kiln::bake::detail {

// Fills page.region from the states, charts and `split` (per texel: 1 where geometry holds or cuts off
// some of its points).
void find_regions(Page& page, const std::vector<char>& split);

// Stage 6. Invalid texels take the mean of their valid (or already filled) 8-neighbours of the same
// chart, ring after ring, until none is left that can be reached; those left (a chart narrower than a
// texel, or wholly inside geometry) take the value of the nearest valid texel in 3-D on any chart or page
// (within 32 texel sizes); then `padding` rings (at least 1) of empty texels around each chart are filled
// the same way from their nearest chart. Texels beyond stay 0.
void dilate(std::span<Page> pages, int padding, float texel_size_metres);

// One seam: an edge that is one edge in 3-D but two in the atlas (or lies on two pages), with the faces
// on both sides within the hard angle. Endpoints in texel space, a0 ↔ b0 and a1 ↔ b1 the same 3-D points.
struct Seam {
  int page_a = 0, page_b = 0;
  glm::vec2 a0, a1, b0, b1;
};
std::vector<Seam> find_seams(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                             std::span<const std::size_t> instance_of_mesh, float hard_angle_degrees);

// Stage 6. Iterated averaging: at points every half texel along each seam, the bilinear lookups on the two
// sides are pulled to their mean by moving the texels under them (a Jacobi step of the least-squares
// problem that seamoptimizer solves directly), `iterations` times. Only texels that hold a value move.
void stitch_seams(std::span<Page> pages, std::span<const Seam> seams, int iterations);

// Bilinear lookup of E at a page UV (glTF convention) over the texels that hold a value, as a renderer
// reads the dilated page.
glm::vec3 sample_page(const Page& page, glm::vec2 uv);

// Stage 7. Edge-aware à-trous filter (5×5 B3 spline, steps 1, 2, 4) of the sky and bounce light (the
// light of the gather rays, which escape or hit: their noise is anti-correlated, so they are filtered
// together), guided by each texel's mean normal and position and never across regions; the emitters' and
// suns' direct light keeps its sharp shadows. `guided` (the cache measured each texel's noise,
// Page::indirect_noise): after each level a texel moves toward the level's value in the share
// noise² / (noise² + the level's noise² + bias²) that minimises the expected error, bias² being what the
// level moves the neighbourhood by beyond the noise; otherwise it takes the filtered value.
void denoise_indirect(Page& page, float texel_size_metres, bool guided);
// What the filter's weights read, per texel of a page, packed so that each tap is one load.
struct FilterGuide {
  struct Texel {
    glm::vec3 position{0.0f};
    std::int32_t region = -1;  // Page::region: the filter reads and writes texels of region ≥ 0
    glm::vec3 normal{0.0f};
    float unused = 0.0f;
  };
  int width = 0, height = 0;
  std::vector<Texel> texels;
  explicit FilterGuide(const Page& page);
};
// The same filter over `values` (per texel of the page, valid texels read and written), with `levels`
// steps (1, 2, 4, …: a footprint of 4 × 2^levels − 3 texels).
void filter_indirect(const FilterGuide& guide, float texel_size_metres, std::vector<glm::vec3>& values, int levels);
// The first level of that filter (step 1) with its weights worked out once, for a filter run again and
// again over one page (the cache between passes): each tap is then one load. Weights are kept in 8 bits
// of the centre tap's.
class FirstLevelFilter {
 public:
  FirstLevelFilter(const Page& page, float texel_size_metres);
  void apply(std::vector<glm::vec3>& values) const;

 private:
  std::ptrdiff_t width_;
  std::vector<std::uint32_t> texel_;                   // the texels of region ≥ 0
  std::vector<std::array<std::uint8_t, 25>> weight_;  // per such texel: its 5 × 5 taps, row by row
};

}  // namespace kiln::bake::detail
