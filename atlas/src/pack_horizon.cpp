// The horizon packer (Lévy, Petitjean, Ray, Maillot 2002, §5), in discrete texel space. Each chart
// (tallest first, longer side vertical) is described per column by the runs of rows its footprint
// occupies, after growing it by the padding to the right and below. Lévy's page keeps one horizon per
// column, so the space under an overhang is lost for good; here each column keeps its list of occupied
// intervals, the horizon being the top of the last one, and a chart may settle into a gap under the
// horizon — inside a ring-shaped chart, beside a tall one — as well as rest on it. For every column the lowest place where all of the chart's columns fit is found, and the
// place whose top edge is lowest wins (ties: the leftmost). Both upright orientations are tried.
// Runs of alike symmetric footprints reuse the resting rows of the one before (place_memoized).
#include <algorithm>
#include <climits>
#include <deque>

#include <tbb/parallel_invoke.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

struct Interval {
  int lo, hi;  // rows [lo, hi)
};

class HorizonPacker final : public PagePacker {
 public:
  HorizonPacker(int width, int height)
      : width_(width), height_(height), columns_(std::size_t(width)),
        first_gap_(std::size_t(width) * kCachedLengths, 0) {}

  bool try_place(Footprint& fp, int padding, int& out_x, int& out_y) override {
    if (fp.width > width_ || fp.height > height_) return false;
    // A footprint that the half turn leaves as it is (rectangles: most charts of architecture) needs one
    // orientation; when it is also the shape of the chart before, the resting rows are kept between them.
    const bool symmetric = std::equal(fp.mask.begin(), fp.mask.begin() + fp.mask.size() / 2, fp.mask.rbegin());
    const bool repeated = fp.width == last_width_ && fp.mask == last_mask_ && padding == last_padding_;
    if ((fp.width <= 2 && fp.height <= 2) || (symmetric && repeated)) return place_memoized(fp, padding, out_x, out_y);
    if (symmetric && fp.mask.size() <= kMaxRememberedMask) {
      last_width_ = fp.width, last_padding_ = padding, last_mask_ = fp.mask;
    } else {
      last_width_ = -1;
    }
    Best as_is = search(fp, padding, profile_[0]);
    Best turned;
    rotate_half_turn(fp);
    if (!symmetric) turned = search(fp, padding, profile_[1]);
    const bool use_turned =
        turned.x >= 0 && (as_is.x < 0 || std::tie(turned.top, turned.x) < std::tie(as_is.top, as_is.x));
    if (!use_turned) rotate_half_turn(fp);  // back
    const Best& best = use_turned ? turned : as_is;
    if (best.x < 0) return false;
    const Profile& prof = profile_[use_turned ? 1 : 0];
    commit(prof, best.x, best.y);
    out_x = best.x;
    out_y = best.y;
    return true;
  }

  // Charts of a texel or two come last and in bulk, most of them alike, and runs of alike small charts
  // are common (sorted by height, architecture's strips). For them the resting row of every column is
  // kept between calls (per footprint shape) and recomputed only where placements since the last call
  // changed the page; the lowest one wins (ties: the leftmost), as search() would choose. The half turn
  // is not tried: it changes little on a texel or two and nothing on a symmetric footprint.
  bool place_memoized(const Footprint& fp, int padding, int& out_x, int& out_y) {
    const int positions = width_ - fp.width + 1;
    const bool same = memo_.valid && memo_.width == fp.width && memo_.height == fp.height && memo_.padding == padding &&
                      memo_.mask == fp.mask;
    if (!same) {
      memo_.valid = true;
      memo_.width = fp.width;
      memo_.height = fp.height;
      memo_.padding = padding;
      memo_.mask = fp.mask;
      build_profile(fp, padding, memo_.profile);
      memo_.row.assign(std::size_t(positions), INT_MAX);
      for (int x = 0; x < positions; ++x) memo_.row[x] = resting_row(memo_.profile, fp.height, x);
    } else {
      const int reach = int(memo_.profile.runs.size());
      for (int c : dirty_)
        for (int x = std::max(0, c - reach + 1); x <= std::min(positions - 1, c); ++x)
          memo_.row[x] = resting_row(memo_.profile, fp.height, x);
    }
    dirty_.clear();
    int best_x = -1;
    for (int x = 0; x < positions; ++x)
      if (memo_.row[x] != INT_MAX && (best_x < 0 || memo_.row[x] < memo_.row[best_x])) best_x = x;
    if (best_x < 0) return false;
    const int y = memo_.row[best_x];
    commit(memo_.profile, best_x, y);
    out_x = best_x;
    out_y = y;
    return true;
  }

  void snapshot() override {
    saved_ = columns_;
    saved_gaps_ = first_gap_;
  }
  void restore() override {
    columns_ = saved_;
    first_gap_ = saved_gaps_;
    memo_.valid = false;
    dirty_.clear();
    last_width_ = -1;
  }

 private:
  struct Profile {
    std::vector<std::vector<Interval>> runs;  // per column of the padded footprint: occupied rows
  };
  struct Best {
    int top = INT_MAX;  // y + height
    int x = -1, y = 0;
  };

  // Occupies the profile's runs at (x, y): rows past the page's top edge are padding and take no room.
  // The columns it changed are remembered for the memo.
  void commit(const Profile& prof, int x, int y) {
    const int span = std::min(int(prof.runs.size()), width_ - x);
    for (int i = 0; i < span; ++i) {
      if (prof.runs[i].empty()) continue;
      for (const Interval& r : prof.runs[i])
        if (y + r.lo < height_) insert(columns_[x + i], {y + r.lo, std::min(height_, y + r.hi)});
      update_first_gaps(x + i);
      dirty_.push_back(x + i);
    }
    if (dirty_.size() > std::size_t(4 * width_)) {  // cheaper to rebuild the memo than to replay this
      memo_.valid = false;
      dirty_.clear();
    }
  }

  // Per column, the first row where a gap of at least 1 … kCachedLengths rows starts: the answer of
  // lowest_free(c, y, length) whenever that row is ≥ y, in O(1) (a shorter gap that starts above y is
  // shorter still below it).
  static constexpr int kCachedLengths = 64;
  static constexpr int kBoundedWidth = 24;  // padded width up to which search() bounds every column
  static constexpr int kSplitWidth = 32;    // padded width from which search() splits its positions

  void update_first_gaps(int x) {
    int* gaps = &first_gap_[std::size_t(x) * kCachedLengths];
    std::fill(gaps, gaps + kCachedLengths, -1);
    // Gaps top to bottom: each one is the first for every still-unset length up to its own.
    int start = 0, filled = 0;  // lengths 1 … filled are set
    auto gap = [&](int lo, int hi) {
      for (int len = filled + 1; len <= std::min(kCachedLengths, hi - lo); ++len) gaps[len - 1] = lo;
      filled = std::max(filled, std::min(kCachedLengths, hi - lo));
    };
    for (const Interval& iv : columns_[x]) {
      gap(start, iv.lo);
      start = iv.hi;
    }
    gap(start, INT_MAX / 2);
  }

  int lowest_free_cached(int x, int y, int length) const {
    if (length >= 1 && length <= kCachedLengths) {
      int g = first_gap_[std::size_t(x) * kCachedLengths + length - 1];
      if (g >= y) return g;
    }
    return lowest_free(columns_[x], y, length);
  }

  // The lowest row ≥ y where [row, row + length) is free in column c.
  static int lowest_free(const std::vector<Interval>& c, int y, int length) {
    auto it = std::upper_bound(c.begin(), c.end(), y, [](int v, const Interval& iv) { return v < iv.hi; });
    for (; it != c.end(); ++it) {
      if (y + length <= it->lo) return y;
      y = std::max(y, it->hi);
    }
    return y;
  }

  static void insert(std::vector<Interval>& c, Interval iv) {
    auto it = std::lower_bound(c.begin(), c.end(), iv.lo, [](const Interval& a, int v) { return a.lo < v; });
    it = c.insert(it, iv);
    // Merge with touching neighbours so the lists stay short.
    if (it != c.begin() && std::prev(it)->hi >= it->lo) {
      std::prev(it)->hi = std::max(std::prev(it)->hi, it->hi);
      it = std::prev(c.erase(it));
    }
    while (std::next(it) != c.end() && std::next(it)->lo <= it->hi) {
      it->hi = std::max(it->hi, std::next(it)->hi);
      c.erase(std::next(it));
    }
  }

  // Runs of the footprint grown by `padding` columns to the right and rows below: column i gathers
  // the runs of columns i − padding … i, each extended by `padding` rows.
  static void build_profile(const Footprint& fp, int padding, Profile& prof) {
    const int w = fp.width + padding;
    prof.runs.assign(std::size_t(w), {});
    for (int cx = 0; cx < fp.width; ++cx) {
      for (int cy = 0; cy < fp.height;) {
        if (!fp.at(cx, cy)) {
          ++cy;
          continue;
        }
        int end = cy;
        while (end < fp.height && fp.at(cx, end)) ++end;
        for (int i = cx; i <= cx + padding; ++i) prof.runs[i].push_back({cy, end + padding});
        cy = end;
      }
    }
    for (auto& col : prof.runs) {
      std::sort(col.begin(), col.end(), [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
      std::vector<Interval> merged;
      for (const Interval& r : col) {
        if (!merged.empty() && r.lo <= merged.back().hi) {
          merged.back().hi = std::max(merged.back().hi, r.hi);
        } else {
          merged.push_back(r);
        }
      }
      col = std::move(merged);
    }
  }

  // The lowest row ≥ start at which the profile rests at column x: y is raised until every run of every
  // column lies in a gap (a fixed point). The columns are checked round-robin from the one that last
  // raised y, and the search ends once `span` columns in a row hold at the current y. INT_MAX when it
  // does not fit there, or when its top edge could not come lower than `beat`.
  int resting_row(const Profile& prof, int fp_height, int x, int start = 0, int beat = INT_MAX) const {
    const int span = std::min(int(prof.runs.size()), width_ - x);
    int y = start;
    if (y + fp_height > height_ || y + fp_height >= beat) return INT_MAX;
    for (int i = 0, clean = 0; clean < span; i = i + 1 == span ? 0 : i + 1) {
      // This column's runs, to their own fixed point at y.
      bool raised = false;
      for (bool moved = true; moved;) {
        moved = false;
        for (const Interval& r : prof.runs[i]) {
          // Padding rows below the page edge need no room.
          const int length = std::min(r.hi, height_ - y) - r.lo;
          if (length <= 0) continue;
          const int at = lowest_free_cached(x + i, y + r.lo, length) - r.lo;
          if (at > y) {
            y = at;
            if (y + fp_height > height_ || y + fp_height >= beat) return INT_MAX;
            moved = raised = true;
          }
        }
      }
      clean = raised ? 1 : clean + 1;
    }
    return y;
  }

  Best search(const Footprint& fp, int padding, Profile& prof) const {
    const int w = fp.width + padding;
    build_profile(fp, padding, prof);
    // The chart's longest run: one lookup there bounds y from below and rejects most columns fast.
    int probe = -1;
    Interval probe_run{0, 0};
    for (int i = 0; i < w; ++i)
      for (const Interval& r : prof.runs[i])
        if (probe < 0 || r.hi - r.lo > probe_run.hi - probe_run.lo) probe = i, probe_run = r;
    const int positions = width_ - fp.width + 1;
    lower_.resize(std::size_t(std::max(positions, 0)));
    for (int x = 0; x < positions; ++x) {
      int lower = 0;
      if (probe >= 0 && probe < std::min(w, width_ - x)) {
        const int length = std::max(1, std::min(probe_run.hi, height_) - probe_run.lo);
        lower = lowest_free_cached(x + probe, probe_run.lo, length) - probe_run.lo;
      }
      lower_[x] = lower;
    }
    // A footprint that fills its box (a rectangle) cannot rest below the first gap of its height in any
    // column it covers: the sliding maximum of those bounds the row from below at every position.
    const bool filled = std::find(fp.mask.begin(), fp.mask.end(), 0) == fp.mask.end();
    if (filled && fp.height <= kCachedLengths && positions > 0) {
      window_.clear();
      const int reach = std::min(w, width_);
      auto gap = [&](int c) { return first_gap_[std::size_t(c) * kCachedLengths + fp.height - 1]; };
      for (int c = 0, x = 0; x < positions; ++c) {
        if (c < width_) {
          while (!window_.empty() && gap(window_.back()) <= gap(c)) window_.pop_back();
          window_.push_back(c);
        }
        if (c - x + 1 < reach && c + 1 < width_) continue;  // the window [x, x + reach) is not full yet
        while (window_.front() < x) window_.pop_front();
        lower_[x] = std::max(lower_[x], gap(window_.front()));
        ++x;
      }
    }
    // A narrow footprint of another shape: every column's longest run must start in a gap at least as
    // long as its rows of the chart itself (padding rows may hang over the page's top edge), so the first
    // such gap, less the run's offset, bounds the row from below; the largest over the columns counts.
    if (!filled && w <= kBoundedWidth && positions > 0) {
      int lo_of[kBoundedWidth], len_of[kBoundedWidth], n = 0;
      for (int i = 0; i < w; ++i) {
        const Interval* longest = nullptr;
        for (const Interval& r : prof.runs[i])
          if (!longest || r.hi - r.lo > longest->hi - longest->lo) longest = &r;
        const int len = longest ? std::min(longest->hi - longest->lo - padding, kCachedLengths) : 0;
        lo_of[i] = longest ? longest->lo : 0;
        len_of[i] = len;
        n += len >= 1 ? 1 : 0;
      }
      if (n > 0)
        for (int x = 0; x < positions; ++x) {
          int bound = lower_[x];
          for (int i = 0; i < w && x + i < width_; ++i)
            if (len_of[i] >= 1) bound = std::max(bound, first_gap_[std::size_t(x + i) * kCachedLengths + len_of[i] - 1] - lo_of[i]);
          lower_[x] = bound;
        }
    }
    // The winner is the least (top edge, x) over all positions, whatever order they are tried in: a
    // wide footprint's positions are split in two halves searched side by side.
    auto search_range = [&](int begin, int end) {
      int first = -1;
      for (int x = begin; x < end; ++x)
        if (first < 0 || lower_[x] < lower_[first]) first = x;
      Best best;
      auto try_column = [&](int x) {
        // A lower top edge wins, or the same one further left; resting_row gives up once it cannot.
        const int beat = best.x >= 0 && x < best.x && best.top < INT_MAX ? best.top + 1 : best.top;
        if (lower_[x] + fp.height > height_ || lower_[x] + fp.height >= beat) return;
        const int y = resting_row(prof, fp.height, x, lower_[x], beat);
        if (y != INT_MAX) best = {y + fp.height, x, y};
      };
      if (first >= 0) try_column(first);
      for (int x = begin; x < end; ++x)
        if (x != first) try_column(x);
      return best;
    };
    if (w < kSplitWidth || positions < 2 * kSplitWidth) return search_range(0, positions);
    const int mid = positions / 2;
    Best left, right;
    tbb::parallel_invoke([&] { left = search_range(0, mid); }, [&] { right = search_range(mid, positions); });
    if (right.x >= 0 && (left.x < 0 || right.top < left.top)) return right;
    return left;
  }

  int width_, height_;
  std::vector<std::vector<Interval>> columns_, saved_;
  std::vector<int> first_gap_, saved_gaps_;  // width × kCachedLengths
  Profile profile_[2];
  struct Memo {
    bool valid = false;
    int width = 0, height = 0, padding = 0;
    std::vector<std::uint8_t> mask;
    Profile profile;
    std::vector<int> row;  // per column: resting row, INT_MAX when it does not fit
  } memo_;
  std::vector<int> dirty_;  // columns changed since memo_.row was brought up to date
  // The footprint of the last chart searched, when symmetric and small enough to compare.
  static constexpr std::size_t kMaxRememberedMask = 1 << 14;
  int last_width_ = -1, last_padding_ = 0;
  std::vector<std::uint8_t> last_mask_;
  mutable std::vector<int> lower_;  // scratch of search()
  mutable std::deque<int> window_;  // scratch of search(): the sliding maximum's columns
};

}  // namespace

std::unique_ptr<PagePacker> make_horizon_packer(int width, int height) {
  return std::make_unique<HorizonPacker>(width, height);
}

}  // namespace kiln::atlas::detail
