// White-box test of the horizon packer's search (pack_horizon.cpp): its bounds, blocks, split halves and
// memo of alike footprints only skip work, so every placement must be the one an exhaustive search over
// a texel grid makes. The definition: a chart claims its texels grown by the padding to the right and
// below (rows and columns past the page's far edges take no room); a place fits where none of its
// claimed texels is claimed already; the place with the lowest top edge wins, then the leftmost; the
// half turn is tried too (not for footprints of at most 2 × 2) and wins only when strictly better.
#include <random>

#include <gtest/gtest.h>

#include "internal.h"

namespace kiln::atlas::detail {
namespace {

class TexelPage {
 public:
  TexelPage(int width, int height) : w_(width), h_(height), claimed_(std::size_t(width) * height, 0) {}

  bool fits(const Footprint& fp, int padding, int x, int y) const {
    return claims(fp, padding, x, y, [&](int px, int py) { return !claimed_[std::size_t(py) * w_ + px]; });
  }
  void occupy(const Footprint& fp, int padding, int x, int y) {
    claims(fp, padding, x, y, [&](int px, int py) { return claimed_[std::size_t(py) * w_ + px] = 1, true; });
  }
  struct Place {
    bool found = false;
    int x = 0, y = 0;
  };
  // The lowest top edge, then the leftmost place (y first: every orientation has the same height).
  Place best(const Footprint& fp, int padding) const {
    for (int y = 0; y + fp.height <= h_; ++y)
      for (int x = 0; x + fp.width <= w_; ++x)
        if (fits(fp, padding, x, y)) return {true, x, y};
    return {};
  }

 private:
  // Calls f on every claimed texel on the page; false as soon as f says so.
  template <class F>
  bool claims(const Footprint& fp, int padding, int x, int y, F&& f) const {
    for (int ty = 0; ty < fp.height; ++ty)
      for (int tx = 0; tx < fp.width; ++tx) {
        if (!fp.at(tx, ty)) continue;
        for (int py = y + ty; py <= std::min(h_ - 1, y + ty + padding); ++py)
          for (int px = x + tx; px <= std::min(w_ - 1, x + tx + padding); ++px)
            if (!f(px, py)) return false;
      }
    return true;
  }
  int w_, h_;
  std::vector<std::uint8_t> claimed_;
};

Footprint turned(Footprint fp) {
  fp.texels = half_turn(fp.texels, fp.height);
  return fp;
}

// A random footprint: a box with notches cut from its sides and holes, at least one texel set; sometimes
// symmetric under the half turn (a full box), the shapes of architecture.
Footprint random_footprint(std::mt19937& rng, int max_side, int max_height = 0) {
  std::uniform_int_distribution<int> side(1, max_side), tall(1, max_height > 0 ? max_height : max_side);
  const int width = side(rng), height = tall(rng);
  std::vector<std::uint8_t> mask(std::size_t(width) * height, 1);
  if (rng() % 3 != 0) {
    const int cuts = int(rng() % 6);
    for (int k = 0; k < cuts; ++k) {
      const int cw = 1 + int(rng() % width), ch = 1 + int(rng() % height);
      const int cx = rng() % 2 ? 0 : width - cw, cy = int(rng() % height);
      for (int y = cy; y < std::min(height, cy + ch); ++y)
        for (int x = cx; x < cx + cw; ++x) mask[std::size_t(y) * width + x] = 0;
    }
    if (std::find(mask.begin(), mask.end(), 1) == mask.end()) mask[0] = 1;
  }
  return footprint_from_mask(width, height, mask);
}

TEST(HorizonPacker, PlacesEveryChartWhereAnExhaustiveSearchDoes) {
  std::mt19937 rng(20261213);
  int placed = 0, refused = 0, turned_wins = 0, memo_runs = 0;
  for (int page = 0; page < 48; ++page) {
    // Widths across blocks of 32 columns; wide footprints split their search in halves. The last pages
    // are tall, with charts hundreds of rows tall (the gap tables' long lengths bound their rows).
    const bool tall = page >= 40;
    const int width = tall ? 40 + int(rng() % 60) : 40 + int(rng() % 120);
    const int height = tall ? 500 + int(rng() % 300) : 30 + int(rng() % 50);
    const int padding = int(rng() % 4);
    const int max_side = tall ? 12 : page % 4 == 0 ? 40 : page % 4 == 1 ? 4 : 14, max_height = tall ? 420 : 0;
    auto packer = make_horizon_packer(width, height);
    TexelPage reference(width, height);
    Footprint last = random_footprint(rng, max_side, max_height);
    for (int chart = 0; chart < 60; ++chart) {
      // Runs of alike footprints, either way up, as the memo sees them in a sorted atlas.
      Footprint fp = rng() % 5 < 2 ? (rng() % 2 ? last : turned(last)) : random_footprint(rng, max_side, max_height);
      if (fp.texels == last.texels || fp.texels == turned(last).texels) ++memo_runs;
      last = fp;
      const bool one_way = fp.width <= 2 && fp.height <= 2;
      const TexelPage::Place as_is = reference.best(fp, padding);
      const TexelPage::Place other = one_way ? TexelPage::Place{} : reference.best(turned(fp), padding);
      const bool use_turned = other.found && (!as_is.found || std::tie(other.y, other.x) < std::tie(as_is.y, as_is.x));
      const TexelPage::Place want = use_turned ? other : as_is;
      const Footprint want_fp = use_turned ? turned(fp) : fp;

      Placement got;
      const bool ok = packer->try_place(fp, padding, got);
      const int x = got.x, y = got.y;
      ASSERT_EQ(ok, want.found) << "page " << page << " chart " << chart;
      if (!ok) {
        ++refused;
        continue;
      }
      ASSERT_EQ(x, want.x) << "page " << page << " chart " << chart;
      ASSERT_EQ(y, want.y) << "page " << page << " chart " << chart;
      ASSERT_EQ(got.turned, use_turned) << "page " << page << " chart " << chart << ": orientation";
      reference.occupy(want_fp, padding, x, y);
      ++placed;
      turned_wins += use_turned;
    }
  }
  // The cases the search must get right all occurred.
  EXPECT_GT(placed, 1000);
  EXPECT_GT(refused, 100);
  EXPECT_GT(turned_wins, 200);
  EXPECT_GT(memo_runs, 500);
}

}  // namespace
}  // namespace kiln::atlas::detail
