// The horizon packer (Lévy, Petitjean, Ray, Maillot 2002, §5), in discrete texel space. Each chart
// (tallest first, longer side vertical) is described per column by the runs of rows its footprint
// occupies, after growing it by the padding to the right and below. Lévy's page keeps one horizon per
// column, so the space under an overhang is lost for good; here each column keeps its list of occupied
// intervals, the horizon being the top of the last one, and a chart may settle into a gap under the
// horizon — inside a ring-shaped chart, beside a tall one — as well as rest on it. For every column the
// lowest place where all of the chart's columns fit is found, and the place whose top edge is lowest wins
// (ties: the leftmost). Both upright orientations are tried, the turned one only for a strictly better
// place than the upright one's (which is all it could win with). The search is exact but skips what cannot
// win: positions are bounded from below per block of 32 and then one by one from the first long-enough
// gap of each column (kept per column and per block), and blocks and positions whose bound cannot beat
// the best so far are not tried. Runs of footprints that claim alike (either way up) keep, per position,
// the resting row or a lower bound of it between them (place_memoized).
#include <algorithm>
#include <climits>
#include <numeric>
#include <span>
#include <tuple>
#include <utility>

#include <tbb/parallel_invoke.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

using Interval = RowRun;  // rows [lo, hi)

class HorizonPacker final : public PagePacker {
 public:
  HorizonPacker(int width, int height)
      : width_(width),
        height_(height),
        blocks_((width + kBlock - 1) / kBlock),
        stride_(gap_stride(width)),
        columns_(std::size_t(width)),
        top_(std::size_t(width), 0),
        first_gap_(std::size_t(stride_) * kGapRows, 0),
        block_gap_(std::size_t(blocks_) * kGapRows, 0) {}

  bool try_place(const Footprint& fp, int padding, Placement& out) override {
    if (fp.width > width_ || fp.height > height_) return false;
    claims_[0] = claimed(fp.texels, fp.height, padding);
    claims_[1] = claimed(half_turn(fp.texels, fp.height), fp.height, padding);
    // A footprint that claims the same either way up (rectangles: most charts of architecture) needs one
    // orientation. When it claims what the chart before did (either way up), the resting rows of its
    // orientations are kept between them.
    const Profile &upright = claims_[0], &turned = claims_[1];
    const bool symmetric = upright == turned;
    const bool repeated = last_valid_ && padding == last_padding_ && fp.height == last_height_ &&
                          (upright == last_profile_ || (!symmetric && turned == last_profile_));
    if (fp.width <= 2 && fp.height <= 2) return place_memoized(fp, padding, 1, out);
    if (repeated) return place_memoized(fp, padding, symmetric ? 1 : 2, out);
    last_valid_ = true;
    last_profile_ = upright, last_padding_ = padding, last_height_ = fp.height;
    const Best as_is = search(upright, fp.width, fp.height, padding);
    Best other;
    if (!symmetric) other = search(turned, fp.width, fp.height, padding, &as_is);  // the turn must do better
    return place_best(as_is, other, out);
  }

  // Charts of a texel or two come last and in bulk, most of them alike, and runs of alike charts are
  // common (sorted by height, architecture's strips). For them each position's resting row is kept
  // between calls (per footprint shape and orientation), or a lower bound of it: at first search()'s
  // bounds, and where a placement since changed the page, the row it had. Only the least entries are
  // made exact (memo_best); the lowest row wins (ties: the leftmost), as search() would choose.
  // `orientations` is 1 (as it is: symmetric shapes, and the half turn changes little on a texel or two)
  // or 2 (also turned, which wins only when strictly better, as in try_place()).
  bool place_memoized(const Footprint& fp, int padding, int orientations, Placement& out) {
    const int positions = width_ - fp.width + 1;
    // The memo of the chart before may hold this chart's orientations the other way round.
    if (orientations == 2 && memo_.valid && memo_.orientations == 2 && !(memo_.o[0].profile == claims_[0]) &&
        memo_.o[1].profile == claims_[0])
      std::swap(memo_.o[0], memo_.o[1]);
    const int height = fp.height;
    const bool same = memo_.valid && memo_.padding == padding && memo_.orientations == orientations &&
                      memo_.height == height && memo_.o[0].profile == claims_[0];
    if (!same) {
      memo_.valid = true;
      memo_.padding = padding;
      memo_.orientations = orientations;
      memo_.height = height;
      for (int k = 0; k < orientations; ++k) {
        Memo::Orientation& o = memo_.o[k];
        o.profile = claims_[k];
        bounds_of(o.profile, fp.width, o.bounds);
        block_bounds(o.bounds, positions, o.block_min);
        o.row.resize(std::size_t(positions));
        for (int x = 0; x < positions; ++x) o.row[x] = o.block_min[std::size_t(x / kBlock)];
        o.exact.assign(std::size_t(positions), 0);
        o.opened.assign(o.block_min.size(), 0);
      }
    } else {
      // The rows of positions whose columns reach a changed column are lower bounds now (placements
      // only take room, so a resting row can only rise).
      std::sort(dirty_.begin(), dirty_.end());
      for (int k = 0; k < orientations; ++k) {
        Memo::Orientation& o = memo_.o[k];
        const int reach = o.profile.width();
        int done = -1;  // positions up to here are marked
        for (int c : dirty_) {
          const int x0 = std::max(done + 1, c - reach + 1), x1 = std::min(positions - 1, c);
          if (x0 <= x1) std::fill(o.exact.begin() + x0, o.exact.begin() + x1 + 1, std::uint8_t(0));
          done = std::max(done, x1);
        }
      }
    }
    dirty_.clear();
    Best best[2];
    for (int k = 0; k < orientations; ++k) best[k] = memo_best(memo_.o[k], height, k == 0 ? nullptr : &best[0]);
    return place_best(best[0], best[1], out);
  }

  void snapshot() override {
    saved_ = columns_;
    saved_top_ = top_;
    saved_gaps_ = first_gap_;
    saved_block_gaps_ = block_gap_;
  }
  void restore() override {
    columns_ = saved_;
    top_ = saved_top_;
    first_gap_ = saved_gaps_;
    block_gap_ = saved_block_gaps_;
    memo_.valid = false;
    dirty_.clear();
    last_valid_ = false;
  }

 private:
  // A footprint's profile: the texels it claims with its padding (claimed()).
  using Profile = ColumnRuns;

  struct Best {
    int top = INT_MAX;  // y + height
    int x = -1, y = 0;
  };

  // Keeps the better of the two orientations' places (the turned one only when strictly better: a lower
  // top edge, or the same one further left) and occupies it.
  bool place_best(const Best& as_is, const Best& turned, Placement& out) {
    const bool use_turned =
        turned.x >= 0 && (as_is.x < 0 || std::tie(turned.top, turned.x) < std::tie(as_is.top, as_is.x));
    const Best& best = use_turned ? turned : as_is;
    if (best.x < 0) return false;
    commit(claims_[use_turned ? 1 : 0], best.x, best.y);
    out.x = best.x;
    out.y = best.y;
    out.turned = use_turned;
    return true;
  }

  // Occupies the profile's runs at (x, y): rows past the page's top edge are padding and take no room.
  // The columns it changed are remembered for the memo.
  void commit(const Profile& prof, int x, int y) {
    const int span = std::min(prof.width(), width_ - x);
    for (int i = 0; i < span; ++i) {
      if (prof.column(i).empty()) continue;
      for (const Interval& r : prof.column(i))
        if (y + r.lo < height_) insert(columns_[x + i], {y + r.lo, std::min(height_, y + r.hi)});
      top_[std::size_t(x + i)] = columns_[x + i].empty() ? 0 : columns_[x + i].back().hi;
      update_first_gaps(x + i);
      dirty_.push_back(x + i);
    }
    if (span > 0) update_block_gaps(x / kBlock, (x + span - 1) / kBlock);
    if (dirty_.size() > std::size_t(4 * width_)) {  // cheaper to rebuild the memo than to replay this
      memo_.valid = false;
      dirty_.clear();
    }
  }

  // Per column, the first row where a gap of at least 1 … kCachedLengths rows starts: the answer of
  // lowest_free(c, y, length) whenever that row is ≥ y, in O(1) (a shorter gap that starts above y is
  // shorter still below it). Then the same for gaps of kLongLengths, which bound tall charts' rows.
  static constexpr int kCachedLengths = 32;
  static constexpr int kLongLengths[] = {48, 64, 96, 128, 192, 256, 384, 512};
  static constexpr int kGapRows = kCachedLengths + int(std::size(kLongLengths));  // rows of first_gap_
  // The row of first_gap_ of the longest cached length ≤ length (≥ 1).
  static int gap_row(int length) {
    if (length <= kCachedLengths) return length - 1;
    int row = kCachedLengths - 1;
    for (int k = 0; k < int(std::size(kLongLengths)) && kLongLengths[k] <= length; ++k) row = kCachedLengths + k;
    return row;
  }
  static constexpr int kSplitWidth = 32;    // padded width from which search() splits its positions
  static constexpr int kBlock = 32;         // columns (and positions) per block of the coarse bound
  static constexpr int kBoundColumns = 16;  // at most this many of a chart's columns bound its rows

  // The least of v[0 … n − 1] (a loop the compiler vectorizes, as it does not std::min_element).
  static int least(const int* v, int n) {
    int m = INT_MAX;
    for (int i = 0; i < n; ++i) m = std::min(m, v[i]);
    return m;
  }
  // Per block of kBlock columns and per length, the least first_gap() over its columns.
  void update_block_gaps(int b0, int b1) {
    for (int row = 0; row < kGapRows; ++row)
      for (int b = b0; b <= b1; ++b) {
        const int* g = &first_gap_[std::size_t(row) * stride_ + std::size_t(b) * kBlock];
        const int n = std::min(kBlock, width_ - b * kBlock);
        block_gap_[std::size_t(row) * blocks_ + b] = least(g, n);
      }
  }

  void update_first_gaps(int x) {
    // Gaps top to bottom: each one is the first for every still-unset length up to its own (the open
    // one above the last interval sets every length left). Column x's entries are `stride` apart (held
    // in locals: a store through an int pointer could change an int member, for all the compiler knows).
    int* const column = first_gap_.data() + x;
    const std::size_t stride = std::size_t(stride_);
    int start = 0, filled = 0, long_filled = 0;  // lengths 1 … filled and long lengths 0 … long_filled − 1 are set
    auto gap = [&](int lo, int hi) {
      const int upto = std::min(kCachedLengths, hi - lo);
      for (int row = filled; row < upto; ++row) column[std::size_t(row) * stride] = lo;  // length row + 1
      filled = std::max(filled, upto);
      for (; long_filled < int(std::size(kLongLengths)) && kLongLengths[long_filled] <= hi - lo; ++long_filled)
        column[std::size_t(kCachedLengths + long_filled) * stride] = lo;
    };
    for (const Interval& iv : columns_[x]) {
      gap(start, iv.lo);
      start = iv.hi;
    }
    gap(start, INT_MAX / 2);
  }

  // The first row of column x where a gap of `length` (1 … kCachedLengths) rows starts; stored by
  // length, then column, so that a sweep over the columns reads one row.
  int first_gap(int length, int x) const { return first_gap_[std::size_t(length - 1) * stride_ + x]; }
  // The rows of first_gap_ are a cache line longer than a whole number of lines: with 1,024 columns a
  // row is 4 KiB, and the lengths of one column, which commit() writes together, would all fall in one
  // set of the L1 cache.
  static int gap_stride(int width) { return (width + 15) / 16 * 16 + 16; }

  int lowest_free_cached(int x, int y, int length) const {
    // Most queries lie above everything in the column: there the answer is y (and the first gap of
    // any length is at most the top).
    if (y >= top_[std::size_t(x)]) return y;
    if (length >= 1 && length <= kCachedLengths) {
      int g = first_gap(length, x);
      if (g >= y) return g;
    }
    return lowest_free(columns_[x], y, length);
  }

  // The lowest row ≥ y where [row, row + length) is free in column c.
  static constexpr std::size_t kWalkedIntervals = 32;  // columns of more intervals are searched
  static int lowest_free(const std::vector<Interval>& c, int y, int length) {
    // The first interval ending above y. Queries come mostly near the top (a few intervals down), where
    // a walk down from it beats a binary search; long columns are searched.
    const Interval* it = c.data() + c.size();
    if (c.size() > kWalkedIntervals) {
      // Branch-free: the first of n intervals ending above y lies in [base, base + n].
      const Interval* base = c.data();
      for (std::size_t n = c.size(); n > 1;) {
        const std::size_t half = n / 2;
        base = base[half - 1].hi <= y ? base + half : base;
        n -= half;
      }
      it = base + (base->hi <= y ? 1 : 0);
    } else {
      while (it != c.data() && (it - 1)->hi > y) --it;
    }
    for (const Interval* end = c.data() + c.size(); it != end; ++it) {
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

  // What bounds a profile's resting rows from below: a column of it (at most kBoundColumns of them,
  // evenly spaced) whose longest run, padding rows included, must start in a gap at least that long (a
  // run cut by the page's top edge lies in the column's open gap above everything, which is longer than
  // any), and the chart's longest run of any length (the probe: one lookup there bounds each position it
  // is tried at).
  struct Bound {
    int column, lo, row;  // a chart column, its longest run's first row, and the row of first_gap_ of the
                          // longest cached length ≤ that run's (gap_row())
  };
  struct Bounds {
    std::vector<Bound> columns;
    int probe = -1;
    Interval probe_run{0, 0};
    std::vector<int> bottom;  // per column of the profile: its first run's first row (kEmpty: no runs)
  };
  static constexpr int kEmpty = INT_MAX / 2;
  // The lowest row ≥ start at which the profile rests at column x: y is raised until every run of every
  // column lies in a gap (a fixed point). The columns are checked round-robin from the one that last
  // raised y, and the search ends once `span` columns in a row hold at the current y, or once y reaches
  // the row from which every column's runs lie above the column's top (above(): the chart rests on the
  // horizon there, which is where most charts come to rest). INT_MAX when it does not fit there, or when
  // its top edge could not come lower than `beat`.
  int resting_row(const Profile& prof, const Bounds& bounds, int fp_height, int x, int start = 0, int beat = INT_MAX,
                  int* blocker = nullptr) const {
    const int span = std::min(prof.width(), width_ - x);
    int y = start;
    if (y + fp_height > height_ || y + fp_height >= beat) return INT_MAX;
    const int on_top = above(bounds, x, span);
    if (y >= on_top) return y;
    int first = blocker && *blocker >= x && *blocker < x + span ? *blocker - x : 0;
    for (int i = first, clean = 0; clean < span; i = i + 1 == span ? 0 : i + 1) {
      // This column's runs, to their own fixed point at y.
      bool raised = false;
      for (bool moved = true; moved;) {
        moved = false;
        for (const Interval& r : prof.column(i)) {
          // Padding rows below the page edge need no room.
          const int length = std::min(r.hi, height_ - y) - r.lo;
          if (length <= 0) continue;
          const int at = lowest_free_cached(x + i, y + r.lo, length) - r.lo;
          if (at > y) {
            y = at;
            if (blocker) *blocker = x + i;
            if (y + fp_height > height_ || y + fp_height >= beat) return INT_MAX;
            if (y >= on_top) return y;
            moved = raised = true;
          }
        }
      }
      clean = raised ? 1 : clean + 1;
    }
    return y;
  }
  // The least row from which the profile at column x lies wholly above the tops of the page's columns
  // (where it fits, whatever lies below).
  int above(const Bounds& bounds, int x, int span) const {
    const int* top = top_.data() + x;
    const int* bottom = bounds.bottom.data();
    int row = INT_MIN;
    for (int i = 0; i < span; ++i) row = std::max(row, top[i] - bottom[i]);
    return row;
  }

  static void bounds_of(const Profile& prof, int fp_width, Bounds& out) {
    out.columns.clear();
    out.probe = -1;
    out.probe_run = {0, 0};
    out.bottom.resize(std::size_t(prof.width()));
    for (int i = 0; i < prof.width(); ++i)
      out.bottom[std::size_t(i)] = prof.column(i).empty() ? kEmpty : prof.column(i)[0].lo;
    const int step = (fp_width + kBoundColumns - 1) / kBoundColumns;
    for (int i = 0; i < prof.width(); ++i) {
      const Interval* longest = nullptr;
      for (const Interval& r : prof.column(i))
        if (!longest || r.hi - r.lo > longest->hi - longest->lo) longest = &r;
      if (!longest) continue;
      if (out.probe < 0 || longest->hi - longest->lo > out.probe_run.hi - out.probe_run.lo)
        out.probe = i, out.probe_run = *longest;
      const int len = longest->hi - longest->lo;
      if (i < fp_width && i % step == 0 && len >= 1) out.columns.push_back({i, longest->lo, gap_row(len)});
    }
  }
  // Per block of kBlock positions, a lower bound on their resting rows (from the blocks' least first gaps).
  void block_bounds(const Bounds& bounds, int positions, std::vector<int>& block_lower) const {
    const int nblocks = (positions + kBlock - 1) / kBlock;
    block_lower.assign(std::size_t(nblocks), 0);
    for (const Bound& b : bounds.columns) {
      const int* gaps = &block_gap_[std::size_t(b.row) * blocks_];
      // The columns x + i of block k's positions lie in at most two blocks of columns: k + c0 and, but in
      // the last block (which may be short), k + c1.
      const int c0 = b.column / kBlock, c1 = (b.column + kBlock - 1) / kBlock;
      for (int k = 0; k + 1 < nblocks; ++k)
        block_lower[k] = std::max(block_lower[k], std::min(gaps[k + c0], gaps[k + c1]) - b.lo);
      const int k = nblocks - 1, first = k * kBlock + b.column, last = positions - 1 + b.column;
      block_lower[k] = std::max(block_lower[k], std::min(gaps[first / kBlock], gaps[last / kBlock]) - b.lo);
    }
  }
  // Per position of block k, a lower bound on its resting row (at least `block_lower`; into `lower`,
  // indexed by position): the probe's lookup, and the first long-enough gap of each bounding column.
  void position_bounds(const Bounds& bounds, int w, int block_lower, int k, int positions,
                       std::vector<int>& lower) const {
    const int x0 = k * kBlock, x1 = std::min(positions, x0 + kBlock);
    if (lower.size() < std::size_t(positions)) lower.resize(std::size_t(positions));
    for (int x = x0; x < x1; ++x) {
      int least = block_lower;
      if (bounds.probe >= 0 && bounds.probe < std::min(w, width_ - x)) {
        const int length = std::max(1, std::min(bounds.probe_run.hi, height_) - bounds.probe_run.lo);
        least = lowest_free_cached(x + bounds.probe, bounds.probe_run.lo, length) - bounds.probe_run.lo;
      }
      lower[x] = least;
    }
    for (const Bound& b : bounds.columns) {
      const int* gaps = &first_gap_[std::size_t(b.row) * stride_ + b.column];  // column x + i
      for (int x = x0; x < x1; ++x) lower[x] = std::max(lower[x], gaps[x] - b.lo);
    }
  }

  // The least (top edge, x) over every position x where the profile fits. Positions are bounded from
  // below twice: per block of kBlock positions (from the blocks' least first gaps) and, in the blocks
  // that may still win, per position; each column of the chart (at most kBoundColumns of them, evenly
  // spaced) has a longest run that must start in a gap at least that long (see Bound), so no position
  // rests below the first such gap less the run's offset. Blocks are opened lowest bound first, positions in them
  // lowest bound first and then left to right; a bound that cannot beat the best so far closes them (a tie goes to the
  // leftmost). With a `rival` (the other orientation's place), only a place strictly better than it counts: the result
  // is then that place or none.
  Best search(const Profile& prof, int fp_width, int fp_height, int padding, const Best* rival = nullptr) {
    const int w = fp_width + padding;
    const int positions = width_ - fp_width + 1;
    if (positions <= 0) return {};
    bounds_of(prof, fp_width, search_bounds_);
    const int nblocks = (positions + kBlock - 1) / kBlock;
    block_bounds(search_bounds_, positions, block_lower_);
    lower_.resize(std::size_t(positions));
    auto open_block = [&](int k) { position_bounds(search_bounds_, w, block_lower_[k], k, positions, lower_); };
    // The winner is the least (top edge, x) over all positions, whatever order they are tried in: a
    // wide footprint's blocks are split in two halves searched side by side.
    auto search_blocks = [&](int k0, int k1, std::vector<int>& by_bound) {
      by_bound.resize(std::size_t(k1 - k0));
      std::iota(by_bound.begin(), by_bound.end(), k0);
      std::stable_sort(by_bound.begin(), by_bound.end(),
                       [&](int a, int b) { return block_lower_[a] < block_lower_[b]; });
      Best best = rival ? *rival : Best{};
      int blocker = -1;  // the page column that last raised a position: likely to raise the next one
      auto try_column = [&](int x) {
        // A lower top edge wins, or the same one further left; resting_row gives up once it cannot.
        const int beat = best.x >= 0 && x < best.x && best.top < INT_MAX ? best.top + 1 : best.top;
        if (lower_[x] + fp_height > height_ || lower_[x] + fp_height >= beat) return;
        const int y = resting_row(prof, search_bounds_, fp_height, x, lower_[x], beat, &blocker);
        if (y != INT_MAX) best = {y + fp_height, x, y};
      };
      for (int k : by_bound) {
        const int top = block_lower_[k] + fp_height;
        if (top > height_ || (best.x >= 0 && top > best.top)) break;  // nor can any block after it
        if (best.x >= 0 && top == best.top && k * kBlock >= best.x) continue;
        open_block(k);
        const int x0 = k * kBlock, x1 = std::min(positions, x0 + kBlock);
        const int first = int(std::min_element(lower_.begin() + x0, lower_.begin() + x1) - lower_.begin());
        try_column(first);
        for (int x = x0; x < x1; ++x)
          if (x != first) try_column(x);
      }
      return best;
    };
    Best found;
    if (w < kSplitWidth || nblocks < 2) {
      found = search_blocks(0, nblocks, by_bound_[0]);
    } else {
      const int mid = nblocks / 2;
      Best left, right;
      tbb::parallel_invoke([&] { left = search_blocks(0, mid, by_bound_[0]); },
                           [&] { right = search_blocks(mid, nblocks, by_bound_[1]); });
      // Either may still be the rival, which need not lie in its half: the least (top, x) of the two.
      found = right.x >= 0 && (left.x < 0 || std::tie(right.top, right.x) < std::tie(left.top, left.x)) ? right : left;
    }
    if (rival && rival->x >= 0 && found.x == rival->x && found.top == rival->top) return {};
    return found;
  }

  int width_, height_;
  int blocks_;  // blocks of kBlock columns
  int stride_;  // ints per row of first_gap_ (gap_stride())
  std::vector<std::vector<Interval>> columns_, saved_;
  std::vector<int> top_, saved_top_;               // per column: the end of its last interval (0 when empty)
  std::vector<int> first_gap_, saved_gaps_;        // kGapRows rows of `stride_`: see first_gap()
  std::vector<int> block_gap_, saved_block_gaps_;  // kGapRows rows of `blocks_`: see update_block_gaps()
  struct Memo {
    bool valid = false;
    int padding = 0;
    int height = 0;        // of the footprint
    int orientations = 1;  // o[0] as the chart is; o[1], when 2, turned
    struct Orientation {
      Profile profile;
      Bounds bounds;                     // of the profile (see search())
      std::vector<int> row;              // per position: resting row (INT_MAX when it does not fit) where
      std::vector<std::uint8_t> exact;   // exact, else a lower bound of it (see memo_best())
      std::vector<int> block_min;        // per block of kBlock positions: its least row
      std::vector<std::uint8_t> opened;  // per block: whether its positions' own bounds were applied
    } o[2];
  } memo_;
  static void update_block_min(Memo::Orientation& o, int b) {
    const std::size_t first = std::size_t(b) * kBlock;
    o.block_min[std::size_t(b)] = least(o.row.data() + first, int(std::min<std::size_t>(kBlock, o.row.size() - first)));
  }
  // The least (top edge, x) of a memoized orientation. Each position holds its resting row, or a lower
  // bound of it (from the blocks' and positions' bounds of search(), or a row that a placement since
  // has made stale); the least entry, leftmost first, is made exact until an exact one is least, which
  // is then the answer: every other position rests at its entry or higher.
  // With a `rival`, it gives up once the least entry could not place it strictly better than that.
  Best memo_best(Memo::Orientation& o, int height, const Best* rival = nullptr) {
    for (;;) {
      const int b =
          int(std::find(o.block_min.begin(), o.block_min.end(), least(o.block_min.data(), int(o.block_min.size()))) -
              o.block_min.begin());
      if (o.block_min[b] == INT_MAX) return {};
      if (rival && rival->x >= 0 && o.block_min[b] + height > rival->top) return {};
      const int x0 = b * kBlock, x1 = std::min(int(o.row.size()), x0 + kBlock);
      if (!o.opened[std::size_t(b)]) {
        position_bounds(o.bounds, o.profile.width(), 0, b, int(o.row.size()), lower_);
        for (int x = x0; x < x1; ++x)
          if (!o.exact[x]) o.row[x] = std::max(o.row[x], lower_[x]);
        o.opened[std::size_t(b)] = 1;
        update_block_min(o, b);
        continue;
      }
      const int x = int(std::find(o.row.begin() + x0, o.row.begin() + x1, o.block_min[b]) - o.row.begin());
      if (rival && rival->x >= 0 && std::make_pair(o.row[x] + height, x) >= std::make_pair(rival->top, rival->x))
        return {};
      if (o.exact[x]) return {o.row[x] + height, x, o.row[x]};
      o.row[x] = resting_row(o.profile, o.bounds, height, x, o.row[x]);
      o.exact[x] = 1;
      update_block_min(o, b);
    }
  }

  std::vector<int> dirty_;  // columns changed since memo_'s rows were brought up to date
  Profile claims_[2];       // what the footprint being placed claims, as it is [0] and turned [1]
  // What the last chart searched claims.
  bool last_valid_ = false;
  int last_padding_ = 0, last_height_ = 0;
  Profile last_profile_;
  // Scratch of search(): its bounds, per position and per block bounds, blocks by bound.
  Bounds search_bounds_;
  std::vector<int> lower_, block_lower_, by_bound_[2];
};

}  // namespace

std::unique_ptr<PagePacker> make_horizon_packer(int width, int height) {
  return std::make_unique<HorizonPacker>(width, height);
}

}  // namespace kiln::atlas::detail
