// Private to kiln::atlas: the data passed between the stages.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"

namespace kiln::atlas::detail {

constexpr std::uint32_t kNone = 0xffffffffu;

// --- weld.cpp ----------------------------------------------------------------------------------------
// One input mesh with positions welded and triangle adjacency found through an OpenMesh halfedge mesh.
struct WeldedMesh {
  std::vector<glm::dvec3> positions;                 // welded vertices
  std::vector<std::array<std::uint32_t, 3>> tris;    // per input triangle: welded vertex ids
  std::vector<std::array<std::uint32_t, 3>> neighbour;  // per triangle and edge (corner e → e+1): the
                                                        // triangle across it, kNone on borders, at
                                                        // non-manifold edges and at hard edges
  std::vector<glm::dvec3> normal;                    // unit face normals (zero for degenerate faces)
  std::vector<double> area;                          // m²
  std::vector<char> degenerate;                      // zero area or repeated vertex: no chart, no texels
};

// `tolerance` is absolute (metres). Edges whose dihedral angle exceeds `hard_angle` (radians) are cut.
WeldedMesh weld(const MeshInput& input, double tolerance, double hard_angle);

// --- segment.cpp ---------------------------------------------------------------------------------------
// Per triangle: its chart (0 … n−1), or kNone for degenerate triangles. Returns the number of charts.
// `shared_edge_bonus` is subtracted from a candidate face's growth cost per edge it shares with the chart
// beyond the first (straighter borders as it grows).
std::uint32_t segment(const WeldedMesh& mesh, const AtlasOptions& options, double shared_edge_bonus,
                      std::vector<std::uint32_t>& chart_of);

// --- unfold.cpp / lscm.cpp -----------------------------------------------------------------------------
struct UnfoldedChart {
  int mesh = 0;
  std::vector<std::uint32_t> faces;     // triangles of the mesh
  std::vector<std::uint32_t> vertices;  // welded vertex ids; local index = position in this list
  std::vector<std::array<int, 3>> corners;  // per face: its corners' local indices
  std::vector<glm::dvec2> uv;           // per local vertex, metres of surface (area-preserving scale)
  bool projected = false;
  double area = 0.0;                    // m²
};

// Unfolds one segmented chart, splitting it (recursively) until every piece passes verification.
void unfold_chart(const WeldedMesh& mesh, int mesh_index, std::vector<std::uint32_t> faces,
                  const AtlasOptions& options, std::vector<UnfoldedChart>& out, std::size_t& splits);

// CGAL's LSCM on a triangle soup with consistent winding; false when CGAL refuses it (not a manifold
// with a border, or the solver fails).
bool lscm(const std::vector<glm::dvec3>& positions, const std::vector<std::array<int, 3>>& tris,
          std::vector<glm::dvec2>& uv);

// --- chart_geometry.cpp ----------------------------------------------------------------------------------
// Rotation angle (radians) that turns the points' convex hull to its minimal-area bounding rectangle,
// with the rectangle's longer side vertical (rotating calipers).
double min_area_rect_angle(const std::vector<glm::dvec2>& points);

// A chart rasterized at one density: the texels its triangles touch (conservatively; small charts see
// kBoxedSide), in a w × h box, as runs of rows per column (what the horizon packer reads): column x's
// runs, top to bottom, are runs[run_begin[x]] … runs[run_begin[x + 1] − 1]. rasterize() makes them
// directly; a footprint made by hand (tests) sets `mask` instead and index_columns() makes the runs from it.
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
struct Footprint {
  int width = 0, height = 0;
  std::vector<std::uint8_t> mask;   // empty, or width * height, row-major
  std::vector<glm::dvec2> uv;       // per local vertex, texel units inside the box
  std::vector<RowRun> runs;
  std::vector<int> run_begin;       // width + 1 entries once indexed
  // What it claims with `claimed_padding` empty texels to its right and below (the horizon packer's
  // profile): width + padding columns of runs, as it is [0] and turned by 180° [1]; made by claim(), swapped
  // by rotate_half_turn(), made again by claim() after index_columns() (claimed_padding −1: none).
  int claimed_padding = -1;
  ColumnRuns claimed[2];
  bool turned = false;              // turned by 180° since it was made (rotate_half_turn())
  bool indexed() const { return run_begin.size() == std::size_t(width) + 1; }
  bool at(int x, int y) const {
    if (!mask.empty()) return mask[std::size_t(y) * width + x] != 0;
    for (int k = run_begin[std::size_t(x)]; k < run_begin[std::size_t(x) + 1]; ++k)
      if (y >= runs[std::size_t(k)].lo && y < runs[std::size_t(k)].hi) return true;
    return false;
  }
};
// A chart whose box is at most kBoxedSide texels both ways claims the whole box: grown by the padding,
// the texels it touches are nearly the box anyway (the same densities on every mesh of bench/atlas), all
// of one box size are then alike (the horizon packer's memo places runs of them: zdm2 packs 40% faster),
// and it needs no rasterizing.
constexpr int kBoxedSide = 4;
Footprint rasterize(const UnfoldedChart& chart, double angle, double scale);
// rasterize() in two steps: the box and UVs (and the runs of a chart that claims its whole box), then the
// runs (when not made yet).
Footprint place_footprint(const UnfoldedChart& chart, double angle, double scale);
void rasterize_runs(const UnfoldedChart& chart, Footprint& fp);
// The side in texels of the box of a chart `size` texels long on that side (rasterize()'s width and height).
int footprint_side(double size);
// The runs of the mask.
void index_columns(Footprint& fp);
// Makes fp.claimed for `padding` (indexing the mask first when the runs are not made yet).
void claim(Footprint& fp, int padding);
// Turns the mask (when set), UVs, (when indexed) column runs and what it claims by 180°.
void rotate_half_turn(Footprint& fp);
// A column of texels as bits, 64 rows a word (rasterize_runs(), check_page()): sets rows y0 … y1.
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
// Gives `into` (not rasterized yet, not turned) the runs and claims of `from`: the same chart at the same
// density, rasterized, and perhaps turned since (the turn undone). Nothing when `from` is not rasterized.
void adopt_runs(Footprint& into, const Footprint& from);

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
  friend void rasterize_runs(const UnfoldedChart& chart, Footprint& fp);
  bool column(int x, int& y0, int& y1) const;  // rows(), inline
  glm::dvec2 a_, b_, c_;          // sorted by x
  double ac_ = 0, ab_ = 0, bc_ = 0;  // slopes dy/dx of the edges that are not vertical
  double ymin_, ymax_;
};

// --- metrics.cpp -------------------------------------------------------------------------------------------
// Overlapping texels (a texel held by a chart before, or off the page) and texels with another chart's
// texel within `padding` (Chebyshev), of (indexed) footprints placed on one width × height page.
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
};

// A page being filled; `try_place` puts a footprint (with `padding` empty texels to its right and below
// it) somewhere free and returns false when it does not fit; it may turn the footprint by 180° (mask and
// UVs together) when that fits better. snapshot/restore undo a failed group; reset empties the page
// (keeping what it allocated, for the next packing).
class PagePacker {
 public:
  virtual ~PagePacker() = default;
  virtual bool try_place(Footprint& fp, int padding, int& x, int& y) = 0;
  virtual void snapshot() = 0;
  virtual void restore() = 0;
  virtual void reset() = 0;
};
std::unique_ptr<PagePacker> make_kdtree_packer(int width, int height);
std::unique_ptr<PagePacker> make_horizon_packer(int width, int height);

}  // namespace kiln::atlas::detail
