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
    ASSERT_EQ(fp.texels.width(), fp.width);
    if (fp.width <= kBoxedSide && fp.height <= kBoxedSide) continue;
    for (int px = 0; px < fp.width; ++px)
      for (int py = 0; py < fp.height; ++py) {
        bool touched = false;
        for (const auto& c : chart.corners)
          touched = touched || triangle_touches_texel(fp.uv[c[0]], fp.uv[c[1]], fp.uv[c[2]], px, py);
        ASSERT_EQ(fp.at(px, py), touched) << "trial " << trial << " texel " << px << ", " << py;
      }
    // Runs are sorted, apart (touching ones merged) and inside the box.
    for (int px = 0; px < fp.width; ++px) {
      const auto column = fp.texels.column(px);
      for (std::size_t k = 0; k < column.size(); ++k) {
        const RowRun& r = column[k];
        ASSERT_TRUE(r.lo >= 0 && r.lo < r.hi && r.hi <= fp.height) << "trial " << trial;
        if (k > 0) {
          ASSERT_LT(column[k - 1].hi, r.lo) << "trial " << trial;
        }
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
    ASSERT_EQ(fp.texels.width(), fp.width);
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

// A random w × h mask with at least one texel set, and the footprint of it.
struct MaskedFootprint {
  std::vector<std::uint8_t> mask;
  Footprint fp;
};
MaskedFootprint random_mask(std::mt19937& rng, int max_side, int density) {
  const int w = 1 + int(rng() % max_side), h = 1 + int(rng() % max_side);
  std::vector<std::uint8_t> mask(std::size_t(w) * h);
  for (auto& m : mask) m = rng() % density == 0 ? 1 : 0;
  mask[rng() % mask.size()] = 1;
  return {mask, footprint_from_mask(w, h, mask)};
}

// What a footprint claims with its padding: its texels grown by `padding` to the right and below, as it
// is and turned by 180° (which turn_half makes the footprint's own).
TEST(Footprint, ClaimsAreTheTexelsGrownByThePaddingEitherWayUp) {
  std::mt19937 rng(5);
  auto claimed_texels = [](const ColumnRuns& c, int w, int h) {
    std::vector<std::uint8_t> t(std::size_t(w) * h, 0);
    for (int x = 0; x < c.width(); ++x)
      for (const RowRun& r : c.column(x))
        for (int y = r.lo; y < r.hi; ++y) t[std::size_t(y) * w + x] = 1;
    return t;
  };
  auto grown = [](const std::vector<std::uint8_t>& mask, int width, int height, int padding) {
    const int w = width + padding, h = height + padding;
    std::vector<std::uint8_t> t(std::size_t(w) * h, 0);
    for (int ty = 0; ty < height; ++ty)
      for (int tx = 0; tx < width; ++tx)
        if (mask[std::size_t(ty) * width + tx])
          for (int y = ty; y <= ty + padding; ++y)
            for (int x = tx; x <= tx + padding; ++x) t[std::size_t(y) * w + x] = 1;
    return t;
  };
  for (int trial = 0; trial < 200; ++trial) {
    auto [mask, fp] = random_mask(rng, 12, 3);
    const int padding = int(rng() % 4);
    std::vector<std::uint8_t> turned_mask = mask;
    std::reverse(turned_mask.begin(), turned_mask.end());  // (x, y) → (w−1−x, h−1−y)
    const int w = fp.width + padding, h = fp.height + padding;
    const ColumnRuns as_is = claimed(fp.texels, fp.height, padding);
    ASSERT_EQ(as_is.width(), w);
    ASSERT_EQ(claimed_texels(as_is, w, h), grown(mask, fp.width, fp.height, padding)) << "trial " << trial;
    const ColumnRuns turned = claimed(half_turn(fp.texels, fp.height), fp.height, padding);
    ASSERT_EQ(claimed_texels(turned, w, h), grown(turned_mask, fp.width, fp.height, padding)) << "trial " << trial;
    turn_half(fp);  // now the turned footprint: it claims what the turn did
    ASSERT_EQ(claimed(fp.texels, fp.height, padding), turned) << "trial " << trial;
    ASSERT_EQ(claimed_texels(claimed(fp.texels, fp.height, padding + 1), w + 1, h + 1),
              grown(turned_mask, fp.width, fp.height, padding + 1))
        << "trial " << trial;
  }
}

// The column runs (what the packers read) are the mask's, and the half turn keeps them so.
TEST(Footprint, ColumnRunsFollowTheMaskThroughAHalfTurn) {
  std::mt19937 rng(3);
  auto expect_runs_of_mask = [](const Footprint& fp, const std::vector<std::uint8_t>& mask) {
    ASSERT_EQ(fp.texels.width(), fp.width);
    for (int x = 0; x < fp.width; ++x) {
      std::vector<std::pair<int, int>> want, got;
      for (int y = 0; y < fp.height; ++y)
        if (mask[std::size_t(y) * fp.width + x]) {
          if (!want.empty() && want.back().second == y) {
            want.back().second = y + 1;
          } else {
            want.emplace_back(y, y + 1);
          }
        }
      for (const RowRun& r : fp.texels.column(x)) got.emplace_back(r.lo, r.hi);
      ASSERT_EQ(got, want) << "column " << x;
      for (int y = 0; y < fp.height; ++y) ASSERT_EQ(fp.at(x, y), mask[std::size_t(y) * fp.width + x] != 0);
    }
  };
  for (int trial = 0; trial < 200; ++trial) {
    auto [mask, fp] = random_mask(rng, 30, 1 + int(rng() % 3));
    expect_runs_of_mask(fp, mask);
    turn_half(fp);
    std::reverse(mask.begin(), mask.end());
    expect_runs_of_mask(fp, mask);
  }
}

}  // namespace
}  // namespace kiln::atlas::detail
