// Quality figures of a finished atlas (docs/atlas.md, "The report"): utilization, L2 and L∞ stretch
// (Sander, Snyder, Gortler, Hoppe 2001: for the map from texture space to the surface with Jacobian
// singular values Γ ≥ γ, L2 = √((Γ² + γ²)/2) and L∞ = Γ; texture space measured in metres at each mesh's
// target density, so an isometry at that density scores 1), flipped triangles, and overlaps and padding
// violations re-counted from the placed footprints. Triangles under a thousandth of a texel in UV area
// are left out of stretch and flip counts (they cover no texel; float UVs make their shape noise).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_invoke.h>

#include "internal.h"

namespace kiln::atlas::detail {

constexpr double kMinTexelArea = 1e-3;  // texels²

namespace {
void compute_uv_stats(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded) {
  AtlasStats& s = atlas.stats;
  const glm::dvec2 size(atlas.width, atlas.height);
  double uv_area = 0.0, area3 = 0.0, l2_sum = 0.0, linf = 0.0;
  std::size_t flipped = 0;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshAtlas& out = atlas.meshes[m];
    const double density =
        out.texel_density > 0.0 ? out.texel_density : atlas.texel_density * double(meshes[m].texel_scale);
    for (std::size_t t = 0; t < out.chart.size(); ++t) {
      if (out.chart[t] == kNone) continue;
      glm::dvec2 p[3];
      glm::dvec3 q[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = glm::dvec2(out.uv[out.indices[3 * t + k]]) * size;  // texels
        q[k] = welded[m].positions[welded[m].tris[t][k]];
      }
      double a = 0.5 * ((p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y));
      double a3 = welded[m].area[t];
      // UVs are stored as floats: a triangle much smaller than a texel can round to zero or negative
      // area without any real fold. Below kMinTexelArea it holds no texel and counts for nothing.
      if (std::abs(a) < kMinTexelArea || !std::isfinite(a)) continue;
      if (a < 0.0) {
        ++flipped;
        continue;
      }
      uv_area += a;
      // Texture coordinates in metres at the target density.
      for (auto& v : p) v /= density;
      double am = a / (density * density);
      glm::dvec3 ss = (q[0] * (p[1].y - p[2].y) + q[1] * (p[2].y - p[0].y) + q[2] * (p[0].y - p[1].y)) / (2.0 * am);
      glm::dvec3 st = (q[0] * (p[2].x - p[1].x) + q[1] * (p[0].x - p[2].x) + q[2] * (p[1].x - p[0].x)) / (2.0 * am);
      double e = glm::dot(ss, ss), f = glm::dot(ss, st), g = glm::dot(st, st);
      double big = std::sqrt(0.5 * ((e + g) + std::sqrt((e - g) * (e - g) + 4.0 * f * f)));
      l2_sum += 0.5 * (e + g) * a3;
      area3 += a3;
      linf = std::max(linf, big);
    }
  }
  s.utilization = atlas.pages > 0 ? uv_area / (double(atlas.pages) * size.x * size.y) : 0.0;
  s.stretch_l2 = area3 > 0.0 ? std::sqrt(l2_sum / area3) : 1.0;
  s.stretch_linf = area3 > 0.0 ? linf : 1.0;
  s.flipped_triangles = flipped;
}
}  // namespace

namespace {

// Overlaps and padding, from the footprints as placed.
void count_page_faults(Atlas& atlas, const std::vector<Footprint>& footprints) {
  AtlasStats& s = atlas.stats;
  s.overlaps = 0;
  s.padding_violations = 0;
  for (int page = 0; page < atlas.pages; ++page) {
    std::vector<PlacedFootprint> placed;
    for (std::size_t c = 0; c < atlas.charts.size(); ++c)
      if (atlas.charts[c].page == page) placed.push_back({&footprints[c], atlas.charts[c].x, atlas.charts[c].y});
    const PageCheck check = check_page(placed, atlas.width, atlas.height, atlas.padding);
    s.overlaps += check.overlaps;
    s.padding_violations += check.padding_violations;
  }
}

// A page as bit columns (64 rows a word, column by column: a footprint's runs of rows are ranges of
// bits). Below, a "line" is a page column and the bits of a line are its rows.
struct BitPage {
  int width, height, words;
  std::vector<std::uint64_t> bits;
  std::uint64_t* line(int x) { return &bits[std::size_t(x) * std::size_t(words)]; }
};

// One chart's bits on the page: lines x0 … x0 + lines − 1, words w0 … w0 + n − 1 of each.
struct Box {
  int x0 = 0, lines = 0, w0 = 0, n = 0;
  std::vector<std::uint64_t> bits;
  std::uint64_t* line(int x) { return &bits[std::size_t(x - x0) * n]; }
  const std::uint64_t* line(int x) const { return &bits[std::size_t(x - x0) * n]; }
  bool holds(int x, int word) const { return x >= x0 && x < x0 + lines && word >= w0 && word < w0 + n; }
};

Box box_of(const PlacedFootprint& c, int grow, int width, int height) {
  Box b;
  const int y0 = std::clamp(c.y - grow, 0, height), y1 = std::clamp(c.y + c.fp->height + grow, 0, height);
  b.x0 = std::clamp(c.x - grow, 0, width);
  b.lines = std::max(0, std::clamp(c.x + c.fp->width + grow, 0, width) - b.x0);
  b.w0 = y0 >> 6;
  b.n = y1 > y0 ? ((y1 - 1) >> 6) - b.w0 + 1 : 0;
  if (b.n == 0) b.lines = 0;  // wholly off the page: no lines to walk
  b.bits.assign(std::size_t(b.lines) * b.n, 0);
  return b;
}

// The chart's texels as bits of its box; texels off the page count as overlaps.
Box own_bits(const PlacedFootprint& c, int width, int height, std::size_t& overlaps) {
  Box b = box_of(c, 0, width, height);
  for (int x = 0; x < c.fp->width; ++x) {
    const int px = c.x + x;
    for (const RowRun& r : c.fp->texels.column(x)) {
      const int lo = c.y + r.lo, hi = c.y + r.hi;
      if (px < 0 || px >= width) {
        overlaps += std::size_t(hi - lo);
        continue;
      }
      const int a = std::max(lo, 0), e = std::min(hi, height);
      overlaps += std::size_t(hi - lo - std::max(0, e - a));
      if (a < e) set_rows(b.line(px) - b.w0, a, e - 1);
    }
  }
  return b;
}

// Each line of the chart's box with its bits spread by 1 … padding rows both ways (across word
// boundaries), in the words of the grown box.
std::vector<std::uint64_t> spread_rows(const Box& b, const Box& grown, int padding) {
  const int margin = padding / 64 + 2;  // empty words on either side of a line
  std::vector<std::uint64_t> line(std::size_t(grown.n + 2 * margin), 0);
  std::vector<std::uint64_t> wide(std::size_t(b.lines) * grown.n, 0);
  for (int x = b.x0; x < b.x0 + b.lines; ++x) {
    std::fill(line.begin(), line.end(), 0);
    const std::uint64_t* m = b.line(x);
    for (int k = 0; k < b.n; ++k) line[std::size_t(b.w0 - grown.w0 + k + margin)] = m[k];
    std::uint64_t* d = &wide[std::size_t(x - b.x0) * grown.n];
    for (int k = 0; k < grown.n; ++k) {
      const std::uint64_t* at = &line[std::size_t(k + margin)];
      std::uint64_t v = at[0];
      for (int shift = 1; shift <= padding; ++shift) {
        const int q = shift >> 6, r = shift & 63;                    // whole words, then bits
        v |= r ? (at[-q] << r) | (at[-q - 1] >> (64 - r)) : at[-q];  // texel y − shift moved to y
        v |= r ? (at[q] >> r) | (at[q + 1] << (64 - r)) : at[q];     // texel y + shift moved to y
      }
      d[k] = v;
    }
  }
  return wide;
}

// Marks the page's texels (of other charts) within `padding` of the chart: its spread lines ORed over
// the lines around each, less its own texels.
void mark_too_close(const PlacedFootprint& c, const Box& b, int padding, const BitPage& page, BitPage& violating) {
  const Box grown = box_of(c, padding, page.width, page.height);
  const std::vector<std::uint64_t> wide = spread_rows(b, grown, padding);
  for (int x = grown.x0; x < grown.x0 + grown.lines; ++x) {
    const int r0 = std::max(b.x0, x - padding), r1 = std::min(b.x0 + b.lines - 1, x + padding);
    std::uint64_t* v = violating.line(x) + grown.w0;
    const std::uint64_t* p = &page.bits[std::size_t(x) * std::size_t(page.words) + std::size_t(grown.w0)];
    for (int k = 0; k < grown.n; ++k) {
      std::uint64_t g = 0;
      for (int r = r0; r <= r1; ++r) g |= wide[std::size_t(r - b.x0) * grown.n + k];
      const int word = grown.w0 + k;
      const std::uint64_t mine = b.holds(x, word) ? b.line(x)[word - b.w0] : 0;
      v[k] |= g & p[k] & ~mine;
    }
  }
}

}  // namespace

// A texel violates the padding when a texel of another chart lies within `padding` of it (Chebyshev
// distance): the violating texels are those two charts cover and the union, over charts A, of (A's
// footprint grown by the padding) ∩ (texels of the page) ∖ (A's own). Growing is two separable bit
// passes over A's box: shifts within each column, then an OR over the columns around it.
PageCheck check_page(std::span<const PlacedFootprint> charts, int width, int height, int padding) {
  PageCheck out;
  const int words = (height + 63) / 64;
  BitPage page{width, height, words, std::vector<std::uint64_t>(std::size_t(words) * width, 0)};
  BitPage violating = page;
  // Pass 1: every chart's texels; a texel a chart before already holds, or one off the page, collides.
  std::vector<Box> own(charts.size());
  for (std::size_t i = 0; i < charts.size(); ++i) {
    const Box& b = own[i] = own_bits(charts[i], width, height, out.overlaps);
    for (int x = b.x0; x < b.x0 + b.lines; ++x) {
      std::uint64_t* p = page.line(x) + b.w0;
      std::uint64_t* v = violating.line(x) + b.w0;  // two charts on a texel: too close
      const std::uint64_t* m = b.line(x);
      for (int k = 0; k < b.n; ++k) {
        out.overlaps += std::size_t(std::popcount(p[k] & m[k]));
        v[k] |= p[k] & m[k];
        p[k] |= m[k];
      }
    }
  }
  // Pass 2: each chart grown by the padding, against the page less its own texels.
  if (padding > 0)
    for (std::size_t i = 0; i < charts.size(); ++i) mark_too_close(charts[i], own[i], padding, page, violating);
  for (std::uint64_t v : violating.bits) out.padding_violations += std::size_t(std::popcount(v));
  return out;
}

void measure(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded,
             const std::vector<Footprint>& footprints) {
  tbb::parallel_invoke([&] { compute_uv_stats(atlas, meshes, welded); }, [&] { count_page_faults(atlas, footprints); });
}

}  // namespace kiln::atlas::detail
