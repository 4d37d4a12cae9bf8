// White-box test of the chart footprint: the per-column spans that rasterize() gathers must be exactly
// the texels that the separating-axis test (the footprint's definition) accepts.
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "internal.h"

namespace kiln::atlas::detail {
namespace {

// Every texel of a 12 × 12 window, both ways, for one triangle.
void expect_same_texels(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  const TriangleColumns tri(a, b, c);
  for (int x = -2; x < 13; ++x) {
    int y0 = 0, y1 = -1;
    const bool any = tri.rows(x, y0, y1);
    for (int y = -2; y < 13; ++y) {
      const bool by_span = any && x >= tri.first && x <= tri.last && y >= y0 && y <= y1;
      ASSERT_EQ(by_span, triangle_touches_texel(a, b, c, x, y))
          << "texel (" << x << ", " << y << ") of triangle (" << a.x << ", " << a.y << ") (" << b.x << ", " << b.y
          << ") (" << c.x << ", " << c.y << ")";
    }
  }
}

TEST(Footprint, ColumnSpansMatchTheSeparatingAxisTest) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(0.0, 10.0), small(-0.6, 0.6);
  for (int i = 0; i < 3000; ++i) {
    glm::dvec2 a(coord(rng), coord(rng)), b, c;
    switch (i % 4) {
      case 0:  // any triangle
        b = {coord(rng), coord(rng)}, c = {coord(rng), coord(rng)};
        break;
      case 1:  // a sliver smaller than a texel
        b = a + glm::dvec2(small(rng), small(rng)), c = a + glm::dvec2(small(rng), small(rng));
        break;
      case 2:  // corners on texel lines and edges along them
        a = glm::floor(a), b = a + glm::dvec2(std::floor(coord(rng) * 0.4), 0.0), c = a + glm::dvec2(0.0, 3.0);
        break;
      default:  // degenerate: a segment, or a point
        b = i % 8 == 3 ? glm::dvec2(coord(rng), coord(rng)) : a, c = 0.5 * (a + b);
        break;
    }
    expect_same_texels(a, b, c);
  }
}

// A chart's runs (rasterize(), column bits 64 rows a word) are the texels any of its triangles touches:
// charts up to 300 rows tall of scattered triangles, so that columns hold several runs, runs cross word
// boundaries and triangles touch or overlap.
TEST(Footprint, ChartRunsAreTheTexelsItsTrianglesTouch) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 60; ++trial) {
    const double width = 20.0 + double(rng() % 60), height = 40.0 + double(rng() % 260);
    std::uniform_real_distribution<double> x(0.0, width), y(0.0, height), step(-12.0, 12.0);
    UnfoldedChart chart;
    const int triangles = 1 + int(rng() % 12);
    for (int t = 0; t < triangles; ++t) {
      const glm::dvec2 a(x(rng), y(rng));
      const int first = int(chart.uv.size());
      chart.uv.push_back(a);
      chart.uv.push_back(a + glm::dvec2(step(rng), 3.0 * step(rng)));
      chart.uv.push_back(t % 3 == 2 ? a + glm::dvec2(0.0, 70.0) : a + glm::dvec2(step(rng), step(rng)));
      chart.corners.push_back({first, first + 1, first + 2});
      chart.faces.push_back(std::uint32_t(t));
    }
    chart.vertices.resize(chart.uv.size());
    std::iota(chart.vertices.begin(), chart.vertices.end(), 0u);
    const Footprint fp = rasterize(chart, 0.0, 1.0);
    ASSERT_TRUE(fp.indexed());
    if (fp.width <= kBoxedSide && fp.height <= kBoxedSide) continue;
    for (int px = 0; px < fp.width; ++px)
      for (int py = 0; py < fp.height; ++py) {
        bool touched = false;
        for (const auto& c : chart.corners)
          touched = touched || triangle_touches_texel(fp.uv[c[0]], fp.uv[c[1]], fp.uv[c[2]], px, py);
        ASSERT_EQ(fp.at(px, py), touched) << "trial " << trial << " texel " << px << ", " << py;
      }
    // Runs are sorted, apart (touching ones merged) and inside the box.
    for (int px = 0; px < fp.width; ++px)
      for (int k = fp.run_begin[std::size_t(px)]; k < fp.run_begin[std::size_t(px) + 1]; ++k) {
        const RowRun& r = fp.runs[std::size_t(k)];
        ASSERT_TRUE(r.lo >= 0 && r.lo < r.hi && r.hi <= fp.height) << "trial " << trial;
        if (k > fp.run_begin[std::size_t(px)]) {
          ASSERT_LT(fp.runs[std::size_t(k) - 1].hi, r.lo) << "trial " << trial;
        }
      }
  }
}

// A chart of at most kBoxedSide texels both ways claims its whole box; a larger one exactly the texels its
// triangles touch.
TEST(Footprint, SmallChartsClaimTheirWholeBox) {
  UnfoldedChart chart;
  chart.faces = {0};
  chart.vertices = {0, 1, 2};
  chart.corners = {{0, 1, 2}};
  chart.uv = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};  // a right triangle: half its box
  for (double scale : {2.5, 3.9, 7.5, 12.0}) {
    const Footprint fp = rasterize(chart, 0.0, scale);
    ASSERT_TRUE(fp.indexed());
    const bool boxed = fp.width <= kBoxedSide && fp.height <= kBoxedSide;
    EXPECT_EQ(boxed, scale < 4.0) << "scale " << scale;
    int claimed = 0;
    for (int x = 0; x < fp.width; ++x)
      for (int y = 0; y < fp.height; ++y) {
        const bool touched = triangle_touches_texel(fp.uv[0], fp.uv[1], fp.uv[2], x, y);
        claimed += fp.at(x, y) ? 1 : 0;
        if (boxed) {
          EXPECT_TRUE(fp.at(x, y)) << "scale " << scale << " texel " << x << ", " << y;
        } else {
          EXPECT_EQ(fp.at(x, y), touched) << "scale " << scale << " texel " << x << ", " << y;
        }
      }
    if (!boxed) {
      EXPECT_LT(claimed, fp.width * fp.height) << "scale " << scale;  // the corner off the triangle
    }
  }
}

// What a footprint claims with its padding: its texels grown by `padding` to the right and below, as it
// is and turned by 180° (which rotate_half_turn swaps).
TEST(Footprint, ClaimsAreTheTexelsGrownByThePaddingEitherWayUp) {
  std::mt19937 rng(5);
  auto claimed_texels = [](const ColumnRuns& c, int w, int h) {
    std::vector<std::uint8_t> t(std::size_t(w) * h, 0);
    for (int x = 0; x < c.width(); ++x)
      for (const RowRun& r : c.column(x))
        for (int y = r.lo; y < r.hi; ++y) t[std::size_t(y) * w + x] = 1;
    return t;
  };
  auto grown = [](const Footprint& fp, int padding) {
    const int w = fp.width + padding, h = fp.height + padding;
    std::vector<std::uint8_t> t(std::size_t(w) * h, 0);
    for (int ty = 0; ty < fp.height; ++ty)
      for (int tx = 0; tx < fp.width; ++tx)
        if (fp.mask[std::size_t(ty) * fp.width + tx])
          for (int y = ty; y <= ty + padding; ++y)
            for (int x = tx; x <= tx + padding; ++x) t[std::size_t(y) * w + x] = 1;
    return t;
  };
  for (int trial = 0; trial < 200; ++trial) {
    Footprint fp;
    fp.width = 1 + int(rng() % 12), fp.height = 1 + int(rng() % 12);
    fp.mask.resize(std::size_t(fp.width) * fp.height);
    for (auto& m : fp.mask) m = rng() % 3 == 0 ? 1 : 0;
    fp.mask[rng() % fp.mask.size()] = 1;
    const int padding = int(rng() % 4);
    Footprint turned = fp;
    std::reverse(turned.mask.begin(), turned.mask.end());
    claim(fp, padding);
    const int w = fp.width + padding, h = fp.height + padding;
    ASSERT_EQ(fp.claimed_padding, padding);
    ASSERT_EQ(fp.claimed[0].width(), w);
    ASSERT_EQ(claimed_texels(fp.claimed[0], w, h), grown(fp, padding)) << "trial " << trial;
    ASSERT_EQ(claimed_texels(fp.claimed[1], w, h), grown(turned, padding)) << "trial " << trial;
    rotate_half_turn(fp);  // now the turned footprint: its claims swap
    ASSERT_EQ(claimed_texels(fp.claimed[0], w, h), grown(turned, padding)) << "trial " << trial;
    claim(fp, padding + 1);  // another padding: made again
    ASSERT_EQ(claimed_texels(fp.claimed[0], w + 1, h + 1), grown(turned, padding + 1)) << "trial " << trial;
  }
}

// The column runs (what the horizon packer reads) are the mask's, and the half turn keeps them so.
TEST(Footprint, ColumnRunsFollowTheMaskThroughAHalfTurn) {
  std::mt19937 rng(3);
  auto expect_runs_of_mask = [](const Footprint& fp) {
    ASSERT_EQ(fp.run_begin.size(), std::size_t(fp.width) + 1);
    for (int x = 0; x < fp.width; ++x) {
      std::vector<std::pair<int, int>> want, got;
      for (int y = 0; y < fp.height; ++y)
        if (fp.at(x, y)) {
          if (!want.empty() && want.back().second == y) {
            want.back().second = y + 1;
          } else {
            want.emplace_back(y, y + 1);
          }
        }
      for (int k = fp.run_begin[x]; k < fp.run_begin[x + 1]; ++k) got.emplace_back(fp.runs[k].lo, fp.runs[k].hi);
      ASSERT_EQ(got, want) << "column " << x;
    }
  };
  for (int trial = 0; trial < 200; ++trial) {
    Footprint fp;
    fp.width = 1 + int(rng() % 30), fp.height = 1 + int(rng() % 30);
    fp.mask.resize(std::size_t(fp.width) * fp.height);
    const int density = 1 + int(rng() % 3);
    for (auto& m : fp.mask) m = rng() % density == 0 ? 1 : 0;
    index_columns(fp);
    expect_runs_of_mask(fp);
    rotate_half_turn(fp);
    expect_runs_of_mask(fp);
  }
}

}  // namespace
}  // namespace kiln::atlas::detail
