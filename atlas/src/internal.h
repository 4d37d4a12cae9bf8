// Private to kiln::atlas: the data passed between the stages.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/core/result.h"

namespace kiln::atlas::detail {

constexpr std::uint32_t kNone = 0xffffffffu;

// --- weld.cpp ----------------------------------------------------------------------------------------
// One input mesh with positions welded and triangle adjacency found through an OpenMesh halfedge mesh.
struct WeldedMesh {
  std::vector<glm::dvec3> positions;                    // welded vertices
  std::vector<std::array<std::uint32_t, 3>> tris;       // per input triangle: welded vertex ids
  std::vector<std::array<std::uint32_t, 3>> neighbour;  // per triangle and edge (corner e → e+1): the
                                                        // triangle across it, kNone on borders, at
                                                        // non-manifold edges and at hard edges
  std::vector<glm::dvec3> normal;                       // unit face normals (zero for degenerate faces)
  std::vector<double> area;                             // m²
  std::vector<char> degenerate;                         // zero area or repeated vertex: no chart, no texels
};

// `tolerance` is absolute (metres). Edges whose dihedral angle exceeds `hard_angle` (radians) are cut.
WeldedMesh weld(const MeshInput& input, double tolerance, double hard_angle);

// Appends to `out` the faces reachable from `start` across neighbours (depth first): `start`, then each
// neighbour g of a face f reached that `take(f, g)` accepts (take marks what it accepts, so that no face
// is taken twice).
template <class Take>
void flood(const WeldedMesh& mesh, std::uint32_t start, std::vector<std::uint32_t>& out, Take&& take) {
  std::vector<std::uint32_t> stack{start};
  while (!stack.empty()) {
    const std::uint32_t f = stack.back();
    stack.pop_back();
    out.push_back(f);
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t g = mesh.neighbour[f][e];
      if (g != kNone && take(f, g)) stack.push_back(g);
    }
  }
}

// --- segment.cpp ---------------------------------------------------------------------------------------
// Per triangle: its chart (0 … n−1), or kNone for degenerate triangles. Returns the number of charts.
// `shared_edge_bonus` is subtracted from a candidate face's growth cost per edge it shares with the chart
// beyond the first (straighter borders as it grows).
std::uint32_t segment(const WeldedMesh& mesh, const AtlasOptions& options, double shared_edge_bonus,
                      std::vector<std::uint32_t>& chart_of);

// --- unfold.cpp / lscm.cpp -----------------------------------------------------------------------------
struct UnfoldedChart {
  int mesh = 0;
  std::vector<std::uint32_t> faces;         // triangles of the mesh
  std::vector<std::uint32_t> vertices;      // welded vertex ids; local index = position in this list
  std::vector<std::array<int, 3>> corners;  // per face: its corners' local indices
  std::vector<glm::dvec2> uv;               // per local vertex, metres of surface (area-preserving scale)
  bool projected = false;
  double area = 0.0;  // m²
};

// Unfolds one segmented chart, splitting it (recursively) until every piece passes verification.
void unfold_chart(const WeldedMesh& mesh, int mesh_index, std::vector<std::uint32_t> faces, const AtlasOptions& options,
                  std::vector<UnfoldedChart>& out, std::size_t& splits);

// CGAL's LSCM on a triangle soup with consistent winding; false when CGAL refuses it (not a manifold
// with a border, or the solver fails).
bool lscm(const std::vector<glm::dvec3>& positions, const std::vector<std::array<int, 3>>& tris,
          std::vector<glm::dvec2>& uv);

// --- chart_geometry.cpp ----------------------------------------------------------------------------------
// Rotation angle (radians) that turns the points' convex hull to its minimal-area bounding rectangle,
// with the rectangle's longer side vertical (rotating calipers).
double min_area_rect_angle(const std::vector<glm::dvec2>& points);

struct RowRun {
  int lo, hi;  // rows [lo, hi)
  bool operator==(const RowRun&) const = default;
};
// Runs of rows per column, flat: column i's runs, top to bottom, are runs[begin[i]] … runs[begin[i + 1] − 1].
struct ColumnRuns {
  std::vector<RowRun> runs;
  std::vector<int> begin = {0};
  int width() const { return int(begin.size()) - 1; }
  std::span<const RowRun> column(int i) const {
    return {runs.data() + begin[std::size_t(i)], runs.data() + begin[std::size_t(i) + 1]};
  }
  bool operator==(const ColumnRuns&) const = default;
};

// A chart rasterized at one density: the texels its triangles touch (conservatively), in a w × h box,
// as runs of rows per column.
struct Footprint {
  int width = 0, height = 0;
  std::vector<glm::dvec2> uv;  // per local vertex, texel units inside the box
  ColumnRuns texels;           // width columns
  bool at(int x, int y) const;
};
// A chart whose box is at most kBoxedSide texels both ways claims the whole box: grown by the padding,
// the texels it touches are nearly the box anyway, all charts of one box size are then alike (which the
// horizon packer's memo of alike shapes reuses), and it needs no rasterizing.
constexpr int kBoxedSide = 4;
Footprint rasterize(const UnfoldedChart& chart, double angle, double scale);
// The side in texels of the box of a chart `size` texels long on that side (rasterize()'s width and height).
int footprint_side(double size);
// A footprint of the set texels of a row-major w × h mask (hand-made footprints in tests), no UVs.
Footprint footprint_from_mask(int width, int height, const std::vector<std::uint8_t>& mask);
// Column runs of a `height`-row box turned by 180°.
ColumnRuns half_turn(const ColumnRuns& runs, int height);
// What runs of a `height`-row box claim with `padding` empty texels to their right and below: width +
// padding columns, each run extended by the padding (the horizon packer's profile).
ColumnRuns claimed(const ColumnRuns& runs, int height, int padding);
// Turns the footprint's UVs and texels by 180° in its box.
void turn_half(Footprint& fp);
// A column of texels as bits, 64 rows a word (rasterize(), check_page()): sets rows y0 … y1.
inline void set_rows(std::uint64_t* line, int y0, int y1) {
  const int k0 = y0 >> 6, k1 = y1 >> 6;
  const std::uint64_t first = ~std::uint64_t(0) << (y0 & 63), last = ~std::uint64_t(0) >> (63 - (y1 & 63));
  if (k0 == k1) {
    line[k0] |= first & last;
  } else {
    line[k0] |= first;
    for (int k = k0 + 1; k < k1; ++k) line[k] = ~std::uint64_t(0);
    line[k1] |= last;
  }
}

// True when the triangle (texel coordinates) may reach texel (x, y): it meets the square
// [x, x+1] × [y, y+1] grown by a thousandth of a texel (float UVs).
bool triangle_touches_texel(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, int x, int y);
// The texels that triangle_touches_texel accepts, column by column: columns first … last may be reached,
// and rows(x, y0, y1) gives column x's rows y0 … y1 (unclipped), false when it has none.
class TriangleColumns {
 public:
  TriangleColumns(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c);
  int first, last;
  bool rows(int x, int& y0, int& y1) const;

 private:
  glm::dvec2 a_, b_, c_;             // sorted by x
  double ac_ = 0, ab_ = 0, bc_ = 0;  // slopes dy/dx of the edges that are not vertical
  double ymin_, ymax_;
};

// --- metrics.cpp -------------------------------------------------------------------------------------------
// Overlapping texels (a texel held by a chart before, or off the page) and texels with another chart's
// texel within `padding` (Chebyshev), of footprints placed on one width × height page.
struct PlacedFootprint {
  const Footprint* fp;
  int x, y;
};
struct PageCheck {
  std::size_t overlaps = 0, padding_violations = 0;
};
PageCheck check_page(std::span<const PlacedFootprint> charts, int width, int height, int padding);

// --- pack_kdtree.cpp / pack_horizon.cpp --------------------------------------------------------------------
struct Placement {
  int page = -1;
  int x = 0, y = 0;
  bool turned = false;  // the footprint goes on the page turned by 180°
};

// A page being filled; `try_place` puts a footprint (with `padding` empty texels to its right and below
// it) somewhere free, perhaps turned by 180° when that fits better, and returns false when it does not
// fit. snapshot/restore undo a failed group.
class PagePacker {
 public:
  virtual ~PagePacker() = default;
  virtual bool try_place(const Footprint& fp, int padding, Placement& out) = 0;
  virtual void snapshot() = 0;
  virtual void restore() = 0;
};
std::unique_ptr<PagePacker> make_kdtree_packer(int width, int height);
std::unique_ptr<PagePacker> make_horizon_packer(int width, int height);
std::unique_ptr<PagePacker> make_packer(Packer kind, int width, int height);

// --- the driver's stages (one file each) -------------------------------------------------------------------
// weld.cpp: every mesh welded with the options' tolerance (relative to all meshes' bounds) and hard angle.
std::vector<WeldedMesh> weld_meshes(std::span<const MeshInput> meshes, const AtlasOptions& options);

// segment.cpp: per mesh, per triangle, its chart.
struct Segmentation {
  std::vector<std::vector<std::uint32_t>> chart_of;  // per mesh, per triangle (kNone: degenerate)
  std::vector<std::uint32_t> charts;                 // per mesh
};
// One segmentation at a fixed texel density; with a resolution, one per shared-edge bonus that gives
// different charts (segment.cpp's kSegmentations; the pack stage keeps the one that fits the page best).
std::vector<Segmentation> segment_meshes(const std::vector<WeldedMesh>& welded, const AtlasOptions& options);

// unfold.cpp: one segmentation's charts, unfolded and turned for packing.
struct ChartSet {
  std::vector<UnfoldedChart> charts;
  std::vector<double> angle;       // per chart: rotation to its minimal-area rectangle, longer side vertical
  std::vector<glm::dvec2> extent;  // per chart: size in metres after the rotation
  std::vector<double> scale;       // per chart: its density multiplier (its mesh's texel_scale and fit)
  std::size_t splits = 0;
};
ChartSet unfold_charts(const std::vector<WeldedMesh>& welded, const Segmentation& segmentation,
                       std::span<const MeshInput> meshes, const AtlasOptions& options);

// pack_page.cpp: one page at one density.
struct PagePacking {
  bool fits = false;
  int width = 0, height = 0, pages = 0;
  std::vector<Footprint> footprints;           // per chart, at this density, turned as placed once finished
  std::vector<Placement> placement;            // per chart
  double placed_area = 0.0, total_area = 0.0;  // padded box areas of the charts placed and of all
  std::size_t failed_chart = 0;                // when it does not fit: the chart that found no room
  std::vector<std::size_t> order;              // the order it was packed in
};
// Whether every chart's box fits a w × h page at this density (before rasterizing: a bad density must
// not allocate gigatexel footprints).
bool boxes_fit(const ChartSet& charts, double density, int width, int height);
std::vector<Footprint> footprints_at(const ChartSet& charts, double density);
// Tallest first, wider first, then alike shapes together: the order the page is filled in.
std::vector<std::size_t> packing_order(const std::vector<Footprint>& fps);
// Largest box area first: the refinement's second order.
std::vector<std::size_t> area_order(const std::vector<Footprint>& fps);
// Places the footprints on one side × side page in this order until one finds no room, or until
// `stop_at` of their padded box area is placed (fits is then false, but nothing failed).
PagePacking pack_in_order(std::vector<Footprint> fps, const std::vector<std::size_t>& order, int side,
                          const AtlasOptions& options, double stop_at = 1.0);
// Every chart at this density on one resolution² page, in packing order.
PagePacking pack_page(const ChartSet& charts, double density, const AtlasOptions& options);
// Turns the footprints that were placed turned, so that they are as they lie on the page.
void finish(PagePacking& packing);

// density_search.cpp: with a resolution, the largest density at which every chart fits one page.
struct DensityFit {
  double density = 0.0;  // 0: nothing found
  PagePacking packing;
  std::size_t packs = 0;              // pages packed to find it
  bool largest_charts_decide = true;  // every failure of the search came among the largest charts
};
// Bracket and bisection. With `above` > 0 only a density higher than it counts; the result is then
// empty (density 0) when none is found.
Result<DensityFit> search_density(const ChartSet& charts, const AtlasOptions& options, double above = 0.0);
// The optional pass after the search: densities 0.5%, 1%, … 5% above `fit`, each packed in two orders
// with up to pack_retries repackings; the highest that fits (density_search.cpp says how steps pass).
// `fit` as it is when pack_retries is 0 or the page has over 2,000 charts.
DensityFit refine_density(const ChartSet& charts, const AtlasOptions& options, DensityFit fit);

// pack_pages.cpp: with a texel density, the smallest page, or several max_size pages.
struct DensityPacking {
  PagePacking packing;
  std::vector<double> mesh_fit;  // per mesh: 1, or less when the mesh alone would overflow a page
};
Result<DensityPacking> pack_at_texel_density(ChartSet& charts, std::span<const MeshInput> meshes,
                                             const AtlasOptions& options, std::vector<std::string>& warnings);

// pack.cpp: the pack stage. Keeps the chart set that packs best in `sets[0]`.
struct PackedAtlas {
  PagePacking packing;
  double density = 0.0;
  std::vector<double> mesh_density;  // per mesh: texels per metre delivered
  std::size_t packs = 0;
};
Result<PackedAtlas> pack_charts(std::vector<ChartSet>& sets, std::span<const MeshInput> meshes,
                                const AtlasOptions& options, std::vector<std::string>& warnings);

// outputs.cpp: the meshes' new vertices, UVs and chart ids, and the charts' records.
void write_outputs(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded,
                   const ChartSet& charts, const PackedAtlas& packed);

// metrics.cpp: utilization, stretch and flips from the meshes' UVs; overlaps and padding violations
// from the charts' placed footprints.
void measure(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded,
             const std::vector<Footprint>& footprints);

}  // namespace kiln::atlas::detail
