// The horizon packer (Lévy, Petitjean, Ray, Maillot 2002, §5), in discrete texel space. The page keeps
// its horizon: per column, the first row still free. A chart (tallest first, longer side vertical) is
// described by its bottom profile (first occupied row per column) and top profile (last occupied row + 1)
// after growing its footprint by the padding to the right and below; it is placed at the column where it
// rests on the horizon wasting the least area between the horizon and its bottom profile, and the horizon
// is raised by its top profile there.
#include <algorithm>
#include <climits>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

class HorizonPacker final : public PagePacker {
 public:
  HorizonPacker(int width, int height) : width_(width), height_(height), horizon_(std::size_t(width), 0) {}

  bool try_place(const Footprint& fp, int padding, int& out_x, int& out_y) override {
    if (fp.width > width_ || fp.height > height_) return false;
    // Profiles of the footprint grown by `padding` columns to the right and rows below.
    const int w = fp.width + padding;
    bottom_.assign(std::size_t(w), INT_MAX);
    top_.assign(std::size_t(w), INT_MIN);
    for (int cx = 0; cx < fp.width; ++cx) {
      int lo = INT_MAX, hi = INT_MIN;
      for (int cy = 0; cy < fp.height; ++cy)
        if (fp.at(cx, cy)) lo = std::min(lo, cy), hi = std::max(hi, cy);
      if (lo == INT_MAX) continue;
      for (int i = cx; i <= cx + padding; ++i) {
        bottom_[i] = std::min(bottom_[i], lo);
        top_[i] = std::max(top_[i], hi + 1 + padding);
      }
    }
    long best_waste = LONG_MAX;
    int best_x = -1, best_y = 0;
    for (int x = 0; x + fp.width <= width_; ++x) {
      const int span = std::min(w, width_ - x);
      int y = 0;
      for (int i = 0; i < span; ++i)
        if (bottom_[i] != INT_MAX) y = std::max(y, horizon_[x + i] - bottom_[i]);
      if (y + fp.height > height_) continue;
      long waste = 0;
      for (int i = 0; i < span && waste < best_waste; ++i)
        if (bottom_[i] != INT_MAX) waste += y + bottom_[i] - horizon_[x + i];
      if (waste < best_waste || (waste == best_waste && y < best_y)) {
        best_waste = waste;
        best_x = x;
        best_y = y;
      }
    }
    if (best_x < 0) return false;
    const int span = std::min(w, width_ - best_x);
    for (int i = 0; i < span; ++i)
      if (top_[i] != INT_MIN) horizon_[best_x + i] = best_y + top_[i];
    out_x = best_x;
    out_y = best_y;
    return true;
  }

  void snapshot() override { saved_ = horizon_; }
  void restore() override { horizon_ = saved_; }

 private:
  int width_, height_;
  std::vector<int> horizon_, saved_, bottom_, top_;
};

}  // namespace

std::unique_ptr<PagePacker> make_horizon_packer(int width, int height) {
  return std::make_unique<HorizonPacker>(width, height);
}

}  // namespace kiln::atlas::detail
