// Quality figures of a finished atlas (DESIGN.md "Quality figures"): utilization, L2 and L∞ stretch
// (Sander, Snyder, Gortler, Hoppe 2001: for the map from texture space to the surface with Jacobian
// singular values Γ ≥ γ, L2 = √((Γ² + γ²)/2) and L∞ = Γ; texture space measured in metres at each mesh's
// target density, so an isometry at that density scores 1), flipped triangles, and overlaps and padding
// violations re-counted from the placed footprints. Triangles under a thousandth of a texel in UV area
// are left out of stretch and flip counts (they cover no texel; float UVs make their shape noise).
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>

#include "internal.h"

namespace kiln::atlas::detail {

constexpr double kMinTexelArea = 1e-3;  // texels²

void compute_stats(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded,
                   const std::vector<UnfoldedChart>& charts, const std::vector<Footprint>& footprints) {
  AtlasStats& s = atlas.stats;
  const glm::dvec2 size(atlas.width, atlas.height);
  double uv_area = 0.0, area3 = 0.0, l2_sum = 0.0, linf = 0.0;
  std::size_t flipped = 0;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshAtlas& out = atlas.meshes[m];
    const double density = out.texel_density > 0.0 ? out.texel_density : atlas.texel_density * double(meshes[m].texel_scale);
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

  // Overlaps and padding, from the footprints as placed.
  s.overlaps = 0;
  s.padding_violations = 0;
  const int w = atlas.width, h = atlas.height, pad = atlas.padding;
  for (int page = 0; page < atlas.pages; ++page) {
    std::vector<std::int32_t> owner(std::size_t(w) * h, -1);
    for (std::size_t c = 0; c < charts.size(); ++c) {
      const Chart& ch = atlas.charts[c];
      if (ch.page != page) continue;
      const Footprint& fp = footprints[c];
      for (int y = 0; y < fp.height; ++y)
        for (int x = 0; x < fp.width; ++x) {
          if (!fp.at(x, y)) continue;
          int px = ch.x + x, py = ch.y + y;
          if (px < 0 || py < 0 || px >= w || py >= h) {
            ++s.overlaps;  // outside the page counts as a collision too
            continue;
          }
          auto& o = owner[std::size_t(py) * w + px];
          if (o >= 0 && o != int(c)) ++s.overlaps;
          o = int(c);
        }
    }
    // A texel violates the padding when another chart owns a texel within `pad` of it (Chebyshev): the
    // smallest and largest owner over its (2 pad + 1)² window differ. Both by separable passes, rows
    // then columns, with empty texels left out (INT32_MAX for the minimum, -1 for the maximum).
    std::vector<std::int32_t> lo(owner.size()), hi(owner.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::int32_t a = INT32_MAX, b = -1;
        for (int nx = std::max(0, x - pad); nx <= std::min(w - 1, x + pad); ++nx) {
          const std::int32_t n = owner[std::size_t(y) * w + nx];
          if (n >= 0) a = std::min(a, n), b = std::max(b, n);
        }
        lo[std::size_t(y) * w + x] = a, hi[std::size_t(y) * w + x] = b;
      }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (owner[std::size_t(y) * w + x] < 0) continue;
        std::int32_t a = INT32_MAX, b = -1;
        for (int ny = std::max(0, y - pad); ny <= std::min(h - 1, y + pad); ++ny) {
          a = std::min(a, lo[std::size_t(ny) * w + x]);
          b = std::max(b, hi[std::size_t(ny) * w + x]);
        }
        s.padding_violations += a != b ? 1 : 0;
      }
  }
}

}  // namespace kiln::atlas::detail
