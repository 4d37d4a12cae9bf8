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

  bool try_place(Footprint& fp, int padding, int& out_x, int& out_y) override {
    if (fp.width > width_ || fp.height > height_) return false;
    // Both orientations that keep the longer side vertical: as is, and turned by 180°.
    Best as_is = search(fp, padding, profile_[0]);
    rotate_half_turn(fp);
    Best turned = search(fp, padding, profile_[1]);
    const bool use_turned = turned.x >= 0 && (as_is.x < 0 || std::tie(turned.waste, turned.y) < std::tie(as_is.waste, as_is.y));
    if (!use_turned) rotate_half_turn(fp);  // back
    const Best& best = use_turned ? turned : as_is;
    const Profile& prof = profile_[use_turned ? 1 : 0];
    if (best.x < 0) return false;
    const int span = std::min(int(prof.top.size()), width_ - best.x);
    for (int i = 0; i < span; ++i)
      if (prof.top[i] != INT_MIN) horizon_[best.x + i] = best.y + prof.top[i];
    out_x = best.x;
    out_y = best.y;
    return true;
  }

  void snapshot() override { saved_ = horizon_; }
  void restore() override { horizon_ = saved_; }

 private:
  struct Profile {
    std::vector<int> bottom, top;  // per column of the padded footprint; INT_MAX / INT_MIN when empty
  };
  struct Best {
    long waste = LONG_MAX;
    int x = -1, y = 0;
  };

  // The resting place with the least wasted area under the chart, for one orientation.
  Best search(const Footprint& fp, int padding, Profile& prof) const {
    // Profiles of the footprint grown by `padding` columns to the right and rows below.
    const int w = fp.width + padding;
    prof.bottom.assign(std::size_t(w), INT_MAX);
    prof.top.assign(std::size_t(w), INT_MIN);
    for (int cx = 0; cx < fp.width; ++cx) {
      int lo = INT_MAX, hi = INT_MIN;
      for (int cy = 0; cy < fp.height; ++cy)
        if (fp.at(cx, cy)) lo = std::min(lo, cy), hi = std::max(hi, cy);
      if (lo == INT_MAX) continue;
      for (int i = cx; i <= cx + padding; ++i) {
        prof.bottom[i] = std::min(prof.bottom[i], lo);
        prof.top[i] = std::max(prof.top[i], hi + 1 + padding);
      }
    }
    Best best;
    for (int x = 0; x + fp.width <= width_; ++x) {
      const int span = std::min(w, width_ - x);
      int y = 0;
      for (int i = 0; i < span; ++i)
        if (prof.bottom[i] != INT_MAX) y = std::max(y, horizon_[x + i] - prof.bottom[i]);
      if (y + fp.height > height_) continue;
      long waste = 0;
      for (int i = 0; i < span && waste < best.waste; ++i)
        if (prof.bottom[i] != INT_MAX) waste += y + prof.bottom[i] - horizon_[x + i];
      if (waste < best.waste || (waste == best.waste && y < best.y)) best = {waste, x, y};
    }
    return best;
  }

  int width_, height_;
  std::vector<int> horizon_, saved_;
  Profile profile_[2];
};

}  // namespace

std::unique_ptr<PagePacker> make_horizon_packer(int width, int height) {
  return std::make_unique<HorizonPacker>(width, height);
}

}  // namespace kiln::atlas::detail
