// White-box test of the atlas's own overlap and padding count (check_page, bit columns): on random pages of
// random footprints — overlapping, touching, off the page, paddings from 0 to 70 — it must give the
// counts of a texel-by-texel definition.
#include <random>

#include <gtest/gtest.h>

#include "internal.h"

namespace kiln::atlas::detail {
namespace {

// The definition: overlaps = texels a chart covers that an earlier chart covers too, plus footprint texels
// off the page; violations = page texels with a texel of another chart within `padding` (Chebyshev).
PageCheck by_texels(const std::vector<PlacedFootprint>& charts, int width, int height, int padding) {
  PageCheck out;
  std::vector<std::vector<int>> owners(std::size_t(width) * height);
  for (std::size_t i = 0; i < charts.size(); ++i) {
    const auto& c = charts[i];
    for (int y = 0; y < c.fp->height; ++y)
      for (int x = 0; x < c.fp->width; ++x) {
        if (!c.fp->at(x, y)) continue;
        const int px = c.x + x, py = c.y + y;
        if (px < 0 || py < 0 || px >= width || py >= height) {
          ++out.overlaps;
          continue;
        }
        auto& o = owners[std::size_t(py) * width + px];
        if (!o.empty()) ++out.overlaps;
        o.push_back(int(i));
      }
  }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const auto& here = owners[std::size_t(y) * width + x];
      if (here.empty()) continue;
      bool bad = false;
      for (int ny = std::max(0, y - padding); ny <= std::min(height - 1, y + padding) && !bad; ++ny)
        for (int nx = std::max(0, x - padding); nx <= std::min(width - 1, x + padding) && !bad; ++nx)
          for (int other : owners[std::size_t(ny) * width + nx])
            for (int mine : here) bad = bad || other != mine;
      out.padding_violations += bad ? 1 : 0;
    }
  return out;
}

TEST(PageCheck, MatchesTheTexelDefinition) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int width = 40 + int(rng() % 160), height = 30 + int(rng() % 90);
    const int padding = trial % 10 == 9 ? 64 + int(rng() % 7) : int(rng() % 5);
    std::vector<Footprint> fps(1 + rng() % 12);
    std::vector<PlacedFootprint> charts;
    for (auto& fp : fps) {
      const int w = 1 + int(rng() % 90), h = 1 + int(rng() % 40);
      std::vector<std::uint8_t> mask(std::size_t(w) * h);
      const int density = 1 + int(rng() % 4);  // 1: full box … 4: a quarter of the texels
      for (auto& m : mask) m = rng() % density == 0 ? 1 : 0;
      fp = footprint_from_mask(w, h, mask);  // check_page reads the runs as bits, by_texels texel by texel
      // Mostly on the page, some hanging over an edge.
      const int x = int(rng() % (width + 20)) - 10, y = int(rng() % (height + 20)) - 10;
      charts.push_back({&fp, x, y});
    }
    const PageCheck want = by_texels(charts, width, height, padding);
    const PageCheck got = check_page(charts, width, height, padding);
    ASSERT_EQ(got.overlaps, want.overlaps) << "trial " << trial;
    ASSERT_EQ(got.padding_violations, want.padding_violations) << "trial " << trial << " padding " << padding;
  }
}

TEST(PageCheck, ApartByThePaddingIsClean) {
  // Two 70 × 3 bars on one row, `padding` empty texels between them: clean; one texel closer: the
  // facing columns of both bars (3 texels each) violate. The same turned a quarter, two 3 × 70 bars in
  // one column, across a 64-row word boundary of the page's bit columns.
  for (bool upright : {false, true}) {
    const int bar_width = upright ? 3 : 70, bar_height = upright ? 70 : 3;
    const Footprint bar = footprint_from_mask(bar_width, bar_height, std::vector<std::uint8_t>(210, 1));
    const int width = upright ? 6 : 300, height = upright ? 300 : 6;
    auto at = [&](int along) { return upright ? PlacedFootprint{&bar, 1, along} : PlacedFootprint{&bar, along, 1}; };
    for (int padding : {1, 2, 5, 64}) {
      const std::vector<PlacedFootprint> apart = {at(0), at(70 + padding)};
      EXPECT_EQ(check_page(apart, width, height, padding).padding_violations, 0u) << padding;
      const std::vector<PlacedFootprint> close = {at(0), at(70 + padding - 1)};
      const PageCheck c = check_page(close, width, height, padding);
      EXPECT_EQ(c.padding_violations, 6u) << padding << (upright ? " upright" : "");
      EXPECT_EQ(c.overlaps, 0u);
    }
  }
}

}  // namespace
}  // namespace kiln::atlas::detail
