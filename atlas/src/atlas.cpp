// build_atlas(): the stages in order — weld, segment, unfold (in parallel over meshes and charts with
// TBB; results are collected in a fixed order so the output does not depend on the thread count), then
// packing at the requested density or, with `resolution`, at the largest density that fits one page
// (found to 0.3% by bisection).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <numeric>
#include <unordered_map>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include "internal.h"

namespace kiln::atlas {

std::string_view to_string(Packer packer) { return packer == Packer::kdtree ? "kdtree" : "horizon"; }

namespace detail {
// metrics.cpp: utilization, stretch and flips from the meshes' UVs; overlaps and padding violations from
// the charts' placed footprints.
void compute_uv_stats(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded);
void count_page_faults(Atlas& atlas, const std::vector<Footprint>& footprints);
}

namespace {

using namespace detail;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxRefinedCharts = 2000;  // above this, no refinement of the density search
// The share of the charts' padded box area a fixed-page trial places before it counts as a candidate.
constexpr double kPrefixArea = 0.8;
// The share of the refinement's tests (refine_density()): there the densities lie at the limit, where
// the charts just after the search's prefix are often the ones that find no room (living room: charts
// 18–34 of 124 when the first 18 hold 80%; the first ~50 hold 95%).
constexpr double kRefinedPrefixArea = 0.95;

// The segmentations tried: the shared-edge bonus of region growing (segment.cpp). 0.05 is the default;
// 0.09 makes straighter borders, which on bench/atlas's meshes lifts spot from 73% to 76% and drops the
// teapot from 71% to 61% — so with --resolution both are packed and the better kept.
constexpr double kSegmentations[] = {0.05, 0.09};

// One segmentation's charts, unfolded and oriented for packing.
struct ChartSet {
  std::vector<UnfoldedChart> charts;
  std::vector<double> angle;        // per chart: rotation to its minimal-area rectangle, longer side vertical
  std::vector<glm::dvec2> extent;   // per chart: size in metres after the rotation
  std::size_t splits = 0;
};

// The threads TBB runs this on: the arena's, within a global_control limit (kiln --threads).
int threads() {
  return int(std::min<std::size_t>(std::size_t(std::max(1, tbb::this_task_arena::max_concurrency())),
                                   tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct PackResult {
  bool ok = false;
  int width = 0, height = 0, pages = 0;
  std::vector<Placement> placement;   // per chart
  std::vector<Footprint> footprints;  // per chart, at this density
  int failed_mesh = -1;               // density mode: a mesh no empty page could hold
};

// A hash of a footprint's shape (its column runs) that it shares with its half turn: alike footprints,
// either way up, hash alike.
std::uint64_t shape_hash(const Footprint& fp) {
  auto mix = [](std::uint64_t h, std::uint64_t v) { return (h ^ v) * 0x100000001b3ull; };
  std::uint64_t as_is = 0xcbf29ce484222325ull, turned = as_is;
  for (int x = 0; x < fp.width; ++x) {
    for (int k = fp.run_begin[std::size_t(x)]; k < fp.run_begin[std::size_t(x) + 1]; ++k)
      as_is = mix(as_is, std::uint64_t(fp.runs[std::size_t(k)].lo) << 32 | std::uint32_t(fp.runs[std::size_t(k)].hi));
    as_is = mix(as_is, 0xffffffffull);
    const int t = fp.width - 1 - x;  // column x of the turned footprint: column t upside down
    for (int k = fp.run_begin[std::size_t(t) + 1] - 1; k >= fp.run_begin[std::size_t(t)]; --k) {
      const RowRun& r = fp.runs[std::size_t(k)];
      turned = mix(turned, std::uint64_t(fp.height - r.hi) << 32 | std::uint32_t(fp.height - r.lo));
    }
    turned = mix(turned, 0xffffffffull);
  }
  return std::min(as_is, turned);
}

// Charts of at most this many rows are ordered by shape too (packing_order()); a trial rasterizes the
// taller ones only when it comes to place them (advance()).
constexpr int kGroupedHeight = 32;

// Charts in packing order: tallest first (the horizon packer's order), wider first, then, among charts of
// at most kGroupedHeight rows, alike shapes together (either way up; groups in order of their first
// chart), then by index. Alike footprints in a row are what the horizon packer's memo reuses: on zdm2
// most of its small and mid-sized charts have a twin somewhere among those of their size. Taller charts'
// order needs no runs, so a trial can rasterize them late.
std::vector<std::size_t> packing_order(const std::vector<Footprint>& fps) {
  std::vector<std::size_t> order(fps.size()), group(fps.size());
  {
    std::unordered_map<std::uint64_t, std::size_t> first;  // shape hash → its first chart
    for (std::size_t c = 0; c < fps.size(); ++c) {
      if (fps[c].height > kGroupedHeight || !fps[c].indexed()) {  // (hand-made footprints: no runs)
        group[c] = c;
        continue;
      }
      group[c] = first.try_emplace(shape_hash(fps[c]), c).first->second;
    }
  }
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (fps[a].height != fps[b].height) return fps[a].height > fps[b].height;
    if (fps[a].width != fps[b].width) return fps[a].width > fps[b].width;
    return group[a] < group[b];
  });
  return order;
}

// Charts in order of bounding-box area, largest first (ties: taller, then by index): the second order
// the refinement tries.
std::vector<std::size_t> area_order(const std::vector<Footprint>& fps) {
  std::vector<std::size_t> order(fps.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const long long sa = (long long)fps[a].width * fps[a].height, sb = (long long)fps[b].width * fps[b].height;
    if (sa != sb) return sa > sb;
    return fps[a].height > fps[b].height;
  });
  return order;
}

std::unique_ptr<PagePacker> make_packer(Packer kind, int w, int h) {
  return kind == Packer::kdtree ? make_kdtree_packer(w, h) : make_horizon_packer(w, h);
}

// Page packers kept for the next packing of the same page size, emptied when taken again: a new horizon
// packer allocates each column's list of intervals anew as the page fills, a tenth of a packing's time on
// the living room. Thread-safe (the refinement packs two orders side by side).
class PackerPool {
 public:
  explicit PackerPool(Packer kind) : kind_(kind) {}
  std::unique_ptr<PagePacker> take(int w, int h) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = spare_.begin(); it != spare_.end(); ++it) {
        if (it->w != w || it->h != h) continue;
        auto packer = std::move(it->packer);
        spare_.erase(it);
        packer->reset();
        return packer;
      }
    }
    return make_packer(kind_, w, h);
  }
  void give(std::unique_ptr<PagePacker> packer, int w, int h) {
    if (!packer) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.size() < kSpare) spare_.push_back({w, h, std::move(packer)});
  }

 private:
  static constexpr std::size_t kSpare = 4;
  struct Spare {
    int w, h;
    std::unique_ptr<PagePacker> packer;
  };
  Packer kind_;
  std::mutex mutex_;
  std::vector<Spare> spare_;
};

// Packs every chart into one w × h page (density mode; the fixed page's packings are Trials).
bool pack_one_page(PackerPool& pool, std::vector<Footprint>& fps, const std::vector<std::size_t>& order,
                   const AtlasOptions& o, int w, int h, std::vector<Placement>& placement) {
  auto packer = pool.take(w, h);
  placement.assign(fps.size(), Placement{});
  bool ok = true;
  for (std::size_t c : order) {
    if (!packer->try_place(fps[c], o.padding, placement[c].x, placement[c].y)) {
      ok = false;
      break;
    }
    placement[c].page = 0;
  }
  pool.give(std::move(packer), w, h);
  return ok;
}

// One page packed at one density, chart by chart, that can stop after a prefix of its order and go on
// later where it stopped. On many pages the fit is decided by the largest charts, which come first: the
// density search then places only a prefix of each trial's order and finishes a candidate only when the
// bracket has closed above it (a failure in the prefix is exact — the whole packing would fail at the
// same chart — while a prefix that fits proves nothing yet).
// How far the density search packs a trial (prefix_length): undecided until a trial's largest charts fit.
enum class Depth { undecided, prefix, whole };

struct Trial {
  Trial() = default;
  Trial(Trial&&) = default;
  Trial& operator=(Trial&&) = default;
  ~Trial() {
    if (pool) pool->give(std::move(packer), width, height);
  }

  PackerPool* pool = nullptr;  // where the packer comes from and goes back to
  int width = 0, height = 0;
  double density = 0.0;
  std::vector<Footprint> footprints;  // this trial's own copies (the packer turns them)
  std::vector<std::size_t> order;
  std::vector<Placement> placement;
  std::unique_ptr<PagePacker> packer;
  std::size_t placed = 0;            // charts of `order` placed so far
  bool failed = false;
  std::size_t failed_at = 0;         // position in `order` of the chart that found no room
  double placed_area = 0.0, total_area = 0.0;  // padded box areas

  // Starts (or starts again, emptying its packer) with the charts in this order.
  void start(PackerPool& from, const AtlasOptions& o, int w, int h, std::vector<std::size_t> chart_order) {
    order = std::move(chart_order);
    if (packer && pool == &from && width == w && height == h) {
      packer->reset();
    } else {
      if (packer) pool->give(std::move(packer), width, height);
      pool = &from, width = w, height = h;
      packer = pool->take(w, h);
    }
    placement.assign(footprints.size(), Placement{});
    placed = 0, failed = false, placed_area = 0.0, total_area = 0.0;
    for (const auto& fp : footprints) total_area += double(fp.width + o.padding) * double(fp.height + o.padding);
  }
  // Places the charts of the order up to position `limit` (or until one finds no room).
  void run(std::size_t limit, int padding) {
    for (limit = std::min(limit, order.size()); !failed && placed < limit; ++placed) {
      const std::size_t c = order[placed];
      if (!packer->try_place(footprints[c], padding, placement[c].x, placement[c].y)) {
        failed = true;
        failed_at = placed;
        return;
      }
      placement[c].page = 0;
      placed_area += double(footprints[c].width + padding) * double(footprints[c].height + padding);
    }
  }
  bool fits() const { return !failed && placed == order.size(); }
  bool pending() const { return !failed && placed < order.size(); }
  // Rows from the bottom of the page up to the top of the highest chart placed.
  int rows_used() const {
    int rows = 1;
    for (std::size_t k = 0; k < placed; ++k) rows = std::max(rows, placement[order[k]].y + footprints[order[k]].height);
    return rows;
  }
  PackResult result(int side) && {
    PackResult r;
    r.ok = fits();
    r.width = r.height = side;
    r.pages = 1;
    r.placement = std::move(placement);
    r.footprints = std::move(footprints);
    return r;
  }
};

// What the density search (search_density()) knows between its trials.
struct SearchState {
  double hi_d = 0.0;  // the lowest failure
  double lo_d = 0.0;  // the highest finished fit
  Trial fitted;       // its packing
  bool fitted_elsewhere = false;  // the fit at lo_d is the first trial, being packed whole beside
  std::vector<Trial> candidates;  // above lo_d, by density: their prefixes fit
  double exponent = 2.0;          // rows used grow as density^exponent
  int lo_rows = 0;                // rows the last trial that fitted (its prefix) used
  int trials = 0;                 // absorbed so far
  bool failed = false;            // the last trial (or finished candidate) failed: next is the bracket's mean
  double next = 0.0;              // the density of the next trial
  double top() const { return candidates.empty() ? lo_d : candidates.back().density; }
};

class AtlasBuilder {
 public:
  AtlasBuilder(std::span<const MeshInput> meshes, const AtlasOptions& o) : meshes_(meshes), o_(o), pool_(o.packer) {}

  Result<Atlas> run();

 private:
  // Whether every chart fits a w × h page at this density, from the rotated extents, before rasterizing
  // (a bad density must not allocate gigatexel masks).
  bool charts_fit(double density, int w, int h) const {
    for (std::size_t c = 0; c < charts_.size(); ++c) {
      double scale = density * mesh_scale(charts_[c].mesh);
      if (extent_[c].x * scale + 1.0 > double(w) || extent_[c].y * scale + 1.0 > double(h)) return false;
    }
    return true;
  }
  std::vector<Footprint> footprints(double density) const {
    std::vector<Footprint> fps(charts_.size());
    tbb::parallel_for(std::size_t(0), charts_.size(), [&](std::size_t c) {
      double scale = density * mesh_scale(charts_[c].mesh);
      fps[c] = rasterize(charts_[c], angle_[c], scale);
    });
    return fps;
  }
  // The texel-density multiplier of mesh m: its texel_scale, times the fit factor that keeps it on one page.
  double mesh_scale(int m) const { return double(meshes_[m].texel_scale) * fit_scale_[m]; }
  bool mesh_fits_a_page(int m, double density) const;
  ChartSet unfold_all(const std::vector<std::vector<std::uint32_t>>& chart_of,
                      const std::vector<std::uint32_t>& chart_count) const;
  void use(ChartSet&& set) {
    charts_ = std::move(set.charts), angle_ = std::move(set.angle), extent_ = std::move(set.extent);
    splits_ = set.splits;
  }
  ChartSet take() { return {std::move(charts_), std::move(angle_), std::move(extent_), splits_}; }
  // The refinement (refine_density()) from the density a search's last packing finishes at, made beside
  // that packing: the search's result, refined, when it ends there.
  struct RefinedAhead {
    double from = 0.0;     // the density it started from (0: none)
    double refined = 0.0;  // where it ended (`from` when no step passed)
    PackResult result;     // the packing of the step that passed last
  };
  Result<void> search_density(PackResult& best, double& density, std::size_t& packs, double beat = 0.0,
                              RefinedAhead* refined = nullptr);
  Result<void> search_density_in_pairs(PackResult& best, double& density, std::size_t& packs);
  double padded_area(double density) const;
  // The density at which the charts' own area fills the resolution² page: the search's upper bound.
  double density_bound() const {
    double area = 0.0;
    for (const auto& c : charts_) area += c.area * mesh_scale(c.mesh) * mesh_scale(c.mesh);
    return double(o_.resolution) / std::sqrt(std::max(area, 1e-300));
  }
  Error does_not_fit() const {
    return Error{ErrorCode::bad_input, std::to_string(charts_.size()) + " charts do not fit one " +
                                           std::to_string(o_.resolution) + "² page with padding " +
                                           std::to_string(o_.padding) + " even at a tiny texel density"};
  }
  double density_for_area(double area, double lo, double hi) const;
  void refine_density(PackResult& best, double& density, std::size_t& packs) const;
  void fit_meshes_to_pages(double density, std::vector<std::string>& warnings);
  Trial fixed_page_trial(double density) const;
  void advance(Trial& t, std::size_t limit) const;
  Trial evaluate_trial(double density) const;
  double rise(const SearchState& s, double at, int rows) const;
  bool absorb(SearchState& s, Trial&& t, double beat);
  std::vector<Footprint> trial_footprints(double density) const;
  template <class Cancelled>
  bool fit_in_order(std::vector<Footprint>& fps, std::vector<std::size_t> order, double density, bool prefix,
                    Trial& out, std::atomic<std::size_t>& packs, Cancelled&& cancelled) const;
  std::size_t prefix_length(const Trial& t) const;
  std::size_t largest_charts(const Trial& t, double share) const;
  Result<PackResult> pack_at_density(double density) const;
  Result<void> check_progress(const char* stage, double f) const {
    if (!report(o_.progress, stage, f)) return Error{ErrorCode::cancelled, "atlas: cancelled"};
    return {};
  }

  std::span<const MeshInput> meshes_;
  const AtlasOptions& o_;
  mutable PackerPool pool_;  // before anything that packs: trials give their packers back to it
  std::vector<WeldedMesh> welded_;
  std::vector<UnfoldedChart> charts_;
  std::vector<double> angle_;
  std::vector<glm::dvec2> extent_;  // per chart: size in metres after the rotation
  std::vector<double> fit_scale_;   // per mesh: 1, or less when the mesh alone would overflow a page
  std::size_t splits_ = 0;          // of the charts in use
  // Whether a fixed-page trial whose largest charts fit counts as a candidate (prefix_length), decided by
  // the first trial of the search that fits its prefix.
  Depth depth_ = Depth::undecided;
  // Whether every packing of the search that failed did so among its largest charts (those holding
  // kRefinedPrefixArea of the area): then the refinement's fit tests place only those, and finish the
  // step that passes last.
  bool prefix_decides_ = true;
};

// Whether mesh m's charts fit one empty max_size page at `density` (the kd-tree packer: fast, and no
// better than the horizon packer on a whole page of one mesh's charts in practice; the final packing
// checks again).
bool AtlasBuilder::mesh_fits_a_page(int m, double density) const {
  std::vector<std::size_t> mine;
  for (std::size_t c = 0; c < charts_.size(); ++c) {
    if (charts_[c].mesh != m) continue;
    const double scale = density * mesh_scale(m);
    if (extent_[c].x * scale + 1.0 > o_.max_size || extent_[c].y * scale + 1.0 > o_.max_size) return false;
    mine.push_back(c);
  }
  std::vector<Footprint> fps(mine.size());
  tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t i) {
    fps[i] = rasterize(charts_[mine[i]], angle_[mine[i]], density * mesh_scale(m));
  });
  auto packer = make_kdtree_packer(o_.max_size, o_.max_size);
  int x = 0, y = 0;
  for (std::size_t i : packing_order(fps))
    if (!packer->try_place(fps[i], o_.padding, x, y)) return false;
  return true;
}

void AtlasBuilder::fit_meshes_to_pages(double density, std::vector<std::string>& warnings) {
  for (std::size_t m = 0; m < meshes_.size(); ++m) {
    if (mesh_fits_a_page(int(m), density)) continue;
    double lo = 0.5, hi = 1.0;  // fit factors: lo fits, hi does not
    while (lo > 1e-6) {
      fit_scale_[m] = lo;
      if (mesh_fits_a_page(int(m), density)) break;
      hi = lo;
      lo *= 0.5;
    }
    for (int i = 0; i < 8; ++i) {
      double mid = std::sqrt(lo * hi);
      fit_scale_[m] = mid;
      (mesh_fits_a_page(int(m), density) ? lo : hi) = mid;
    }
    fit_scale_[m] = lo;
    char line[200];
    std::snprintf(line, sizeof line,
                  "mesh %zu does not fit one %d² page at %.4g texels per metre: it gets %.4g (raise --max-size to keep "
                  "the density)",
                  m, o_.max_size, density * double(meshes_[m].texel_scale), density * mesh_scale(int(m)));
    warnings.push_back(line);
  }
}

// A trial of the density search: every chart's box at this density, tallest first, nothing placed yet
// (charts of over kGroupedHeight rows are rasterized when advance() comes to them: a trial that fails
// early, or stops after its largest charts, needs few of them); failed from the start when a chart is
// larger than the page (nothing placed: the search halves).
Trial AtlasBuilder::fixed_page_trial(double density) const {
  Trial t;
  t.density = density;
  if (!charts_fit(density, o_.resolution, o_.resolution)) {
    t.failed = true;
    return t;
  }
  t.footprints = trial_footprints(density);
  t.start(pool_, o_, o_.resolution, o_.resolution, packing_order(t.footprints));
  return t;
}

// Every chart's box at this density, rasterized when of at most kGroupedHeight rows (packing_order() groups
// those by shape); advance() rasterizes the others when it comes to them.
std::vector<Footprint> AtlasBuilder::trial_footprints(double density) const {
  std::vector<Footprint> fps(charts_.size());
  tbb::parallel_for(std::size_t(0), charts_.size(), [&](std::size_t c) {
    fps[c] = place_footprint(charts_[c], angle_[c], density * mesh_scale(charts_[c].mesh));
    if (fps[c].height <= kGroupedHeight) rasterize_runs(charts_[c], fps[c]);
  });
  return fps;
}

// Places the trial's charts up to position `limit` of its order (Trial::run), rasterizing those not yet
// rasterized just ahead of the packing, in batches that bring the charts ready to eight, 16, 32, … : most
// trials of the search and the refinement fail among the first dozen charts of a prefix of fifty (the
// living room).
void AtlasBuilder::advance(Trial& t, std::size_t limit) const {
  limit = std::min(limit, t.order.size());
  std::vector<std::size_t> missing;
  for (std::size_t ready = t.placed; !t.failed && t.placed < limit;) {
    const std::size_t end = std::min(limit, std::max(ready + 8, 2 * ready));
    missing.clear();
    for (std::size_t k = ready; k < end; ++k)
      if (!t.footprints[t.order[k]].indexed()) missing.push_back(t.order[k]);
    tbb::parallel_for(std::size_t(0), missing.size(),
                      [&](std::size_t i) { rasterize_runs(charts_[missing[i]], t.footprints[missing[i]]); });
    ready = end;
    t.run(end, o_.padding);
  }
}

// One trial of the density search, packed as far as prefix_length() says (while the depth is undecided:
// its largest charts, kPrefixArea; search_density() then packs the rest for the verdict).
Trial AtlasBuilder::evaluate_trial(double density) const {
  Trial t = fixed_page_trial(density);
  if (!t.failed) advance(t, prefix_length(t));
  return t;
}

// How much of a trial's order is placed before it counts as a candidate: the charts that hold
// kPrefixArea of the padded box area (the largest, first in the order). Where the first trial found the
// small charts raising the top of the page above the largest ones, those holding kRefinedPrefixArea,
// until a packing fails after them (prefix_decides_). Pages where the small charts at the end of the
// order decide are packed whole: those of thousands of charts, and those where a packing failed after
// its largest charts or a candidate failed when finished.
std::size_t AtlasBuilder::prefix_length(const Trial& t) const {
  const std::size_t n = t.order.size();
  if (n > kMaxRefinedCharts) return n;
  if (depth_ == Depth::whole) return prefix_decides_ ? largest_charts(t, kRefinedPrefixArea) : n;
  return largest_charts(t, kPrefixArea);
}

// How many of the first charts of a trial's order hold `share` of its padded box area.
std::size_t AtlasBuilder::largest_charts(const Trial& t, double share) const {
  const std::size_t n = t.order.size();
  std::size_t k = 0;
  for (double area = 0.0; k < n && area < share * t.total_area; ++k) {
    const Footprint& fp = t.footprints[t.order[k]];
    area += double(fp.width + o_.padding) * double(fp.height + o_.padding);
  }
  return k;
}

// One order's fit test of the refinement at one density: a chart that finds no room moves to the front
// and the page is packed again, up to pack_retries times (a chart that no longer fits late in the order
// often fits early, the small charts after it filling what it leaves); stops early once `cancelled()`
// says so. Each attempt is packed whole, or with `prefix` only as far as its largest charts
// (kRefinedPrefixArea of the area): a fit of those is then a candidate, pending in `out`, that refine_density()
// finishes if its step is the one kept. True when it fitted (or its largest charts did): `out` is that
// packing.
template <class Cancelled>
bool AtlasBuilder::fit_in_order(std::vector<Footprint>& fps, std::vector<std::size_t> order, double density,
                                bool prefix, Trial& out, std::atomic<std::size_t>& packs,
                                Cancelled&& cancelled) const {
  Trial t;
  t.density = density;
  t.footprints = fps;
  // What an attempt starts from: the order, and which charts the attempts before left turned. Packing
  // is deterministic, so once a start comes round again, every attempt after it fails as before.
  using Start = std::pair<std::vector<std::size_t>, std::vector<bool>>;
  std::vector<Start> seen;
  auto start = [&] {
    Start s{order, std::vector<bool>(t.footprints.size())};
    for (std::size_t c = 0; c < t.footprints.size(); ++c) s.second[c] = t.footprints[c].turned;
    return s;
  };
  seen.push_back(start());
  for (int attempt = 0; attempt <= o_.pack_retries && !cancelled(); ++attempt) {
    ++packs;
    t.start(pool_, o_, o_.resolution, o_.resolution, order);
    advance(t, prefix ? largest_charts(t, kRefinedPrefixArea) : t.order.size());
    if (!t.failed) {
      out = std::move(t);
      return true;
    }
    auto it = std::find(order.begin(), order.end(), t.order[t.failed_at]);
    std::rotate(order.begin(), it, it + 1);
    Start next = start();
    if (std::find(seen.begin(), seen.end(), next) != seen.end()) break;
    seen.push_back(std::move(next));
  }
  // The charts these attempts rasterized, for the step's other order (the same density).
  for (std::size_t c = 0; c < fps.size(); ++c) adopt_runs(fps[c], t.footprints[c]);
  return false;
}

// Density mode: the smallest square page (multiple of 4) that holds everything, else several
// max_size pages with every mesh's charts kept together on one page.
Result<PackResult> AtlasBuilder::pack_at_density(double density) const {
  PackResult r;
  if (!charts_fit(density, o_.max_size, o_.max_size)) {
    return Error{ErrorCode::bad_input, "a chart is larger than one " + std::to_string(o_.max_size) + "² page at " +
                                           std::to_string(density) +
                                           " texels per metre; lower --texel-density or raise --max-size"};
  }
  r.footprints = footprints(density);
  const auto order = packing_order(r.footprints);
  double area = 0.0;
  int widest = 1, tallest = 1;
  for (const auto& fp : r.footprints) {
    area += double(fp.width + o_.padding) * double(fp.height + o_.padding);
    widest = std::max(widest, fp.width);
    tallest = std::max(tallest, fp.height);
  }
  auto round4 = [](double v) { return int(std::ceil(v / 4.0)) * 4; };
  int side = std::max({round4(std::sqrt(area)), round4(widest), round4(tallest)});
  while (side <= o_.max_size) {
    if (pack_one_page(pool_, r.footprints, order, o_, side, side, r.placement)) {
      int used_w = 0, used_h = 0;
      for (std::size_t c = 0; c < r.placement.size(); ++c) {
        used_w = std::max(used_w, r.placement[c].x + r.footprints[c].width);
        used_h = std::max(used_h, r.placement[c].y + r.footprints[c].height);
      }
      r.width = std::max(4, round4(used_w));
      r.height = std::max(4, round4(used_h));
      r.pages = 1;
      r.ok = true;
      return r;
    }
    if (side == o_.max_size) break;
    side = std::min(o_.max_size, round4(side * 1.05));
  }
  // Several pages of max_size: meshes largest first, each into the first page that takes all its charts.
  r.width = r.height = o_.max_size;
  std::vector<double> mesh_area(meshes_.size(), 0.0);
  std::vector<std::vector<std::size_t>> of_mesh(meshes_.size());
  for (std::size_t c : order) {
    of_mesh[charts_[c].mesh].push_back(c);
    mesh_area[charts_[c].mesh] += double(r.footprints[c].width) * r.footprints[c].height;
  }
  std::vector<std::size_t> mesh_order(meshes_.size());
  std::iota(mesh_order.begin(), mesh_order.end(), 0);
  std::stable_sort(mesh_order.begin(), mesh_order.end(), [&](std::size_t a, std::size_t b) { return mesh_area[a] > mesh_area[b]; });
  std::vector<std::unique_ptr<PagePacker>> pages;
  r.placement.assign(charts_.size(), Placement{});
  for (std::size_t m : mesh_order) {
    if (of_mesh[m].empty()) continue;
    bool placed = false;
    for (std::size_t p = 0; p <= pages.size() && !placed; ++p) {
      const bool fresh = p == pages.size();
      if (fresh) pages.push_back(make_packer(o_.packer, r.width, r.height));
      pages[p]->snapshot();
      bool all = true;
      for (std::size_t c : of_mesh[m]) {
        all = pages[p]->try_place(r.footprints[c], o_.padding, r.placement[c].x, r.placement[c].y);
        if (!all) break;
        r.placement[c].page = int(p);
      }
      if (all) {
        placed = true;
      } else {
        pages[p]->restore();
        if (fresh) {  // not even an empty page holds it: the caller lowers this mesh's density
          r.ok = false;
          r.failed_mesh = int(m);
          return r;
        }
      }
    }
  }
  r.pages = int(pages.size());
  r.ok = true;
  return r;
}

// Unfolds every chart of one segmentation (in parallel; collected in a fixed order so the output does not
// depend on the thread count) and turns each to its minimal-area rectangle.
ChartSet AtlasBuilder::unfold_all(const std::vector<std::vector<std::uint32_t>>& chart_of,
                                  const std::vector<std::uint32_t>& chart_count) const {
  struct Task {
    int mesh;
    std::vector<std::uint32_t> faces;
  };
  std::vector<Task> tasks;
  for (std::size_t m = 0; m < meshes_.size(); ++m) {
    std::vector<std::vector<std::uint32_t>> faces(chart_count[m]);
    for (std::uint32_t t = 0; t < chart_of[m].size(); ++t)
      if (chart_of[m][t] != kNone) faces[chart_of[m][t]].push_back(t);
    for (auto& f : faces) tasks.push_back({int(m), std::move(f)});
  }
  std::vector<std::vector<UnfoldedChart>> unfolded(tasks.size());
  std::vector<std::size_t> splits(tasks.size(), 0);
  tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t i) {
    unfold_chart(welded_[tasks[i].mesh], tasks[i].mesh, std::move(tasks[i].faces), o_, unfolded[i], splits[i]);
  });
  ChartSet set;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    set.splits += splits[i];
    for (auto& c : unfolded[i]) set.charts.push_back(std::move(c));
  }
  set.angle.resize(set.charts.size());
  set.extent.resize(set.charts.size());
  tbb::parallel_for(std::size_t(0), set.charts.size(), [&](std::size_t c) {
    set.angle[c] = min_area_rect_angle(set.charts[c].uv);
    const double co = std::cos(set.angle[c]), si = std::sin(set.angle[c]);
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& p : set.charts[c].uv) {
      glm::dvec2 q(co * p.x - si * p.y, si * p.x + co * p.y);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    set.extent[c] = hi - lo;
  });
  return set;
}

// The largest density at which the charts in use fit one resolution² page. The density that fills the
// page with no padding and no waste is an upper bound (hi); the first trial is 80% of it. Until something
// fits, each failure steps down by √(share of the charts' padded area that found room), 3% at least (by
// half when a chart is larger than the page, or after ten failures). A fit that leaves rows free at the
// top of the page predicts the next trial, (page rows ÷ rows used)^(1/k) higher, rows used growing as
// density^k (k = 2 to begin with, then measured between the last two fits); a fit that fills the page
// steps up by 1%; a failure above a fit takes the bracket's geometric mean. Stops when the last fit (lo)
// and the lowest failure above it (hi) are within 0.3%. With `beat` > 0 only a density above it counts:
// the first trial is just above it, and when that fails the search ends with nothing (density 0).
//
// Each trial places only its prefix (prefix_length): one that fails there fails; one that fits it is a
// candidate and counts as a fit for the next trial. When the bracket closes above the highest candidate,
// that one is finished: it either fits (the result) or fails further down its order, and then the next
// candidate below is the top of the bracket, and so on.
Result<void> AtlasBuilder::search_density(PackResult& best, double& density, std::size_t& packs,
                                          double beat, RefinedAhead* refined) {
  if (charts_.size() > kMaxRefinedCharts && beat <= 0.0) return search_density_in_pairs(best, density, packs);
  const double tolerance = 1.003;
  const int max_trials = 40;
  // With a second core, packings the search may take next run beside the one it waits for (below); the
  // search uses one only where it is the trial it takes next, so the result does not depend on them.
  const bool beside = threads() > 1;
  SearchState s;
  s.hi_d = density_bound();
  s.next = beat > 0.0 ? beat * tolerance : s.hi_d * 0.8;
  auto can_go_on = [&](const SearchState& st) { return st.trials < max_trials && st.next > 0.0 && std::isfinite(st.next); };
  // The bracket has closed: above the highest candidate (which is finished next), or above the last fit.
  auto closed = [&](const SearchState& st) {
    return (!st.candidates.empty() && st.hi_d <= st.candidates.back().density * tolerance) ||
           (st.lo_d > 0.0 && st.hi_d <= st.lo_d * tolerance);
  };
  // After a failure, the trial that follows if the next one fails too (the geometric mean of the bracket
  // it would leave) is packed beside it, with the depth it was packed to. (After a fit the next trial
  // rises from it, and most often fits: spot's search creeps up by 1% through a dozen candidates, where
  // a trial beside each took the cores its own rasterizing and searching would have used.)
  Trial spare;
  Depth spare_depth = depth_;
  bool spare_decides = prefix_decides_;
  density = 0.0;
  for (;;) {
    if (!can_go_on(s)) return does_not_fit();
    const double trial = s.next;
    Trial t;
    if (spare.density > 0.0 && spare.density == trial && spare_depth == depth_ && spare_decides == prefix_decides_) {
      t = std::move(spare);
      spare = Trial{};
    } else {
      if (spare.density > 0.0) ++packs, spare = Trial{};  // packed, not used
      const double if_failed = s.top() > 0.0 ? std::sqrt(s.top() * trial) : 0.0;
      if (beside && s.failed && depth_ != Depth::undecided && if_failed > 0.0) {
        spare_depth = depth_, spare_decides = prefix_decides_;
        tbb::parallel_invoke([&] { t = evaluate_trial(trial); }, [&] { spare = evaluate_trial(if_failed); });
      } else {
        t = evaluate_trial(trial);
      }
    }
    ++packs;
    if (depth_ == Depth::undecided && t.pending()) {
      // The first trial whose largest charts fit: the rest are packed for the verdict — where they all
      // hide under the top of the largest, a fit of the largest decides, and trials stop after them from
      // then on (`prefix`); else they go on further (`whole`, prefix_length()). Beside that packing the
      // search goes on as though the verdict were `prefix` (this trial then fits with the rows of its
      // prefix) until it is known: those trials are the search's when it is, and are dropped otherwise.
      const int prefix_rows = t.rows_used();
      SearchState guess;  // before the first verdict there are no candidates, and this fit is the highest
      guess.hi_d = s.hi_d, guess.exponent = s.exponent, guess.lo_rows = s.lo_rows, guess.trials = s.trials + 1;
      const double lo = s.top();
      if (lo > 0.0 && trial > lo * 1.0001 && prefix_rows > s.lo_rows)
        guess.exponent = std::clamp(std::log(double(prefix_rows) / s.lo_rows) / std::log(trial / lo), 0.5, 3.0);
      guess.lo_d = trial, guess.lo_rows = prefix_rows, guess.fitted_elsewhere = true;
      guess.next = rise(guess, trial, prefix_rows);
      const bool decides = prefix_decides_;
      std::size_t guessed = 0;
      depth_ = Depth::prefix;
      if (beside) {
        std::atomic<bool> known{false};
        tbb::parallel_invoke([&] { advance(t, t.order.size()), known = true; },
                             [&] {
                               while (!known && can_go_on(guess) && !closed(guess)) {
                                 ++guessed;
                                 if (!absorb(guess, evaluate_trial(guess.next), beat)) break;
                               }
                             });
      } else {
        advance(t, t.order.size());
      }
      packs += guessed;
      if (t.fits() && t.rows_used() == prefix_rows) {
        if (guess.fitted_elsewhere) guess.fitted = std::move(t), guess.fitted_elsewhere = false;
        s = std::move(guess);
      } else {
        depth_ = Depth::whole;
        prefix_decides_ = decides;
        if (!absorb(s, std::move(t), beat)) return {};
      }
    } else if (!absorb(s, std::move(t), beat)) {
      return {};
    }
    // The bracket has closed above the highest candidate: finish it, and the next below while they fail.
    while (!s.candidates.empty() && s.hi_d <= s.candidates.back().density * tolerance) {
      Trial& c = s.candidates.back();
      // If it fits, the search ends here: with `refined`, the refinement from it is made beside.
      if (refined && o_.pack_retries > 0) {
        RefinedAhead ahead_refined;
        ahead_refined.from = ahead_refined.refined = c.density;
        std::size_t refine_packs = 0;
        tbb::parallel_invoke([&] { advance(c, c.order.size()); },
                             [&] { refine_density(ahead_refined.result, ahead_refined.refined, refine_packs); });
        packs += refine_packs;
        if (c.fits()) *refined = std::move(ahead_refined);
      } else {
        advance(c, c.order.size());
      }
      if (c.fits()) {
        s.lo_d = c.density;
        s.fitted = std::move(c);
        s.candidates.clear();
        break;
      }
      s.hi_d = c.density;
      s.failed = true;
      depth_ = Depth::whole;  // this page's fit is decided by its small charts too
      prefix_decides_ = false;
      const double share = c.placed_area / c.total_area;
      s.candidates.pop_back();
      if (beat > 0.0 && s.top() == 0.0) return {};
      s.next = s.top() > 0.0 ? std::sqrt(s.top() * s.hi_d) : s.hi_d * std::min(0.97, std::sqrt(share));
    }
    if (auto c = check_progress("atlas: pack", std::min(1.0, double(s.trials) / 8.0)); !c) return c.error();
    if (s.lo_d > 0.0 && s.hi_d <= s.lo_d * tolerance) {
      if (spare.density > 0.0) ++packs;
      density = s.lo_d;
      best = std::move(s.fitted).result(o_.resolution);
      return {};
    }
  }
}

// The trial after a fit at `at` whose charts (or their prefix) reach `rows` rows of the page.
double AtlasBuilder::rise(const SearchState& s, double at, int rows) const {
  double next = at * (rows < o_.resolution ? std::pow(double(o_.resolution) / double(rows), 1.0 / s.exponent) * 0.997 : 1.01);
  if (!(next > at * 1.001 && next < s.hi_d / 1.001)) next = std::min(at * 1.01, std::sqrt(at * s.hi_d));
  return next;
}

// Takes a trial of the density search into its state, and sets the next trial. False when, with `beat`,
// the search ends with nothing (a failure with nothing above `beat` fitting).
bool AtlasBuilder::absorb(SearchState& s, Trial&& t, double beat) {
  const double trial = t.density;
  const int index = s.trials++;
  s.failed = t.failed;
  if (!t.failed) {
    const int rows = t.rows_used();
    // Rows used grow as density^k: k = 2 for charts that stack (area over a fixed width), nearer 1
    // where the tallest charts set the height; k is measured from the last two fits.
    const double lo = s.top();
    if (lo > 0.0 && trial > lo * 1.0001 && rows > s.lo_rows)
      s.exponent = std::clamp(std::log(double(rows) / s.lo_rows) / std::log(trial / lo), 0.5, 3.0);
    s.lo_rows = rows;
    s.next = rise(s, trial, rows);
    if (t.fits()) {
      s.lo_d = trial;
      s.fitted = std::move(t);
      s.fitted_elsewhere = false;
      s.candidates.clear();
    } else {
      s.candidates.push_back(std::move(t));
    }
    return true;
  }
  if (!t.order.empty() && t.failed_at >= largest_charts(t, kRefinedPrefixArea)) prefix_decides_ = false;
  if (beat > 0.0 && s.top() == 0.0) return false;
  s.hi_d = trial;
  // Nothing fits yet: a chart larger than the page (nothing placed), or ten failures in a row, halve the
  // density.
  const double share = t.total_area > 0.0 ? t.placed_area / t.total_area : 0.0;
  const bool halve = share <= 0.0 || index >= 10;
  s.next = s.top() > 0.0 ? std::sqrt(s.top() * s.hi_d) : trial * (halve ? 0.5 : std::min(0.97, std::sqrt(share)));
  return true;
}

// The charts' padded box area at a density, from their extents: a trial's total_area, before rasterizing.
double AtlasBuilder::padded_area(double density) const {
  double area = 0.0;
  for (std::size_t c = 0; c < charts_.size(); ++c) {
    const double scale = density * mesh_scale(charts_[c].mesh);
    area += double(footprint_side(extent_[c].x * scale) + o_.padding) *
            double(footprint_side(extent_[c].y * scale) + o_.padding);
  }
  return area;
}

// The density in [lo, hi] at which the padded box area reaches `area` (to 0.01%; hi when it does not).
double AtlasBuilder::density_for_area(double area, double lo, double hi) const {
  while (hi > lo * 1.0001) {
    const double mid = std::sqrt(lo * hi);
    (padded_area(mid) < area ? lo : hi) = mid;
  }
  return hi;
}

// The density search for pages of thousands of charts. Every trial is packed whole there (the small
// charts decide the fit) and a packing runs on one core, so each round packs two densities side by side.
// Where they go comes from the padded box area A(d) of the charts, computed from their extents: a fit
// whose charts reach `rows` of the page's rows shows a capacity of about A(d) × page rows ÷ rows (the
// rows above would fill as the ones below did), a failure one of the area it placed (more than the page
// holds at the limit: what was left would not fit around it). Each round packs the densities 1.45 steps of
// the tolerance either side of where A meets the geometric mean of the best capacity a fit showed and the
// capacity of the lowest failure above it (without such a failure: where A meets the fit's capacity, and
// one step above it); before any fit, densities 1% and 4% under what the failures showed (half the
// lowest failure after five rounds); in the first round, A = the page's area (padded boxes with no
// waste: a likely fit) and 80% of the bound of the charts' own area. Stops when the highest fit and the
// lowest failure above it are within three steps of the tolerance (0.9%: a round that brackets the
// estimate closes the search, zdm2 in two rounds, at most 0.9% of density given up where
// search_density() would go on to 0.3%), or after 20 rounds with the highest fit; a wider bracket that
// the capacities cannot narrow is cut in three. The pairs do not depend on the thread count, so neither
// does the result.
Result<void> AtlasBuilder::search_density_in_pairs(PackResult& best, double& density, std::size_t& packs) {
  const double tolerance = 1.003, page = double(o_.resolution) * double(o_.resolution);
  // Each packing of thousands of charts costs a tenth of a second or more: the search stops once its
  // bracket is within three steps of the tolerance, where a round that brackets the estimate stops it.
  const double close = tolerance * tolerance * tolerance;
  const double bound = density_bound();
  struct Failure {
    double density, placed_area;
  };
  std::vector<Failure> failures;
  double lo_d = 0.0;           // the highest fit
  double fit_capacity = 0.0;   // the most a fit short of the page's top showed (0: none yet)
  Trial fitted;
  density = 0.0;
  const int max_rounds = 20;
  for (int round = 0;; ++round) {
    // The lowest failure above the highest fit, and the capacity it showed (0: a chart larger than the page).
    double hi_d = bound, fail_capacity = std::numeric_limits<double>::infinity();
    for (const Failure& f : failures)
      if (f.density > lo_d && f.density <= hi_d) hi_d = f.density, fail_capacity = f.placed_area;
    if (lo_d > 0.0 && (hi_d <= lo_d * close || round == max_rounds)) {
      density = lo_d;
      best = std::move(fitted).result(o_.resolution);
      return {};
    }
    auto in_three = [&](double lo, double hi, double* d) {
      const double q = std::cbrt(hi / lo);
      d[0] = lo * q, d[1] = lo * q * q;
    };
    double d[2];
    if (lo_d > 0.0) {
      // The fit's capacity is low (the rows above would fill better than the ones below did: zdm2's is
      // 2% low from a fit at 82% of the page), the failure's high: their geometric mean, when there is
      // a failure to go by, with the pair 1.45 steps of the tolerance either side of it, so that a limit
      // within ±0.43% of it is bracketed within three steps, which closes the search.
      const bool both = fit_capacity > 0.0 && std::isfinite(fail_capacity) && fail_capacity > fit_capacity;
      const double capacity = both ? std::sqrt(fit_capacity * fail_capacity) : fit_capacity;
      const double p = capacity > 0.0 ? density_for_area(capacity, lo_d, hi_d) : 0.0;
      const double spread = both ? std::pow(tolerance, 1.45) : 1.0;
      if (hi_d > lo_d * std::pow(tolerance, 3) && p > lo_d * tolerance && p * tolerance < hi_d) {
        d[0] = std::max(p / spread, lo_d * tolerance), d[1] = std::min(p * spread, hi_d / tolerance);
        if (!(d[1] > d[0] * 1.0001)) d[0] = p, d[1] = p * tolerance;
      } else {
        // No rows to go by (the fit reached the page's top, or its capacity points at the fit itself):
        // the bracket up to what the failure showed, in three.
        double top = hi_d;
        if (std::isfinite(fail_capacity) && fail_capacity > 0.0) top = std::min(top, density_for_area(fail_capacity, lo_d, hi_d));
        in_three(lo_d, std::max(top, std::min(hi_d, lo_d * std::pow(tolerance, 3))), d);
      }
    } else if (failures.empty()) {
      d[1] = bound * 0.8;
      d[0] = std::min(density_for_area(page, bound * 1e-3, bound), d[1] * 0.95);
    } else {
      // Nothing fits yet: a chart larger than the page, or five rounds of failures, halve the density.
      const bool halve = !(fail_capacity > 0.0) || round >= 5;
      const double p = halve ? hi_d * 0.5 : density_for_area(fail_capacity, bound * 1e-6, hi_d);
      d[1] = std::min(p / 1.01, hi_d / tolerance), d[0] = d[1] / 1.03;
    }
    if (round == max_rounds || !(d[0] > 0.0) || !std::isfinite(d[1])) {
      return does_not_fit();
    }
    Trial t[2];
    tbb::parallel_invoke([&] { t[0] = evaluate_trial(d[0]); }, [&] { t[1] = evaluate_trial(d[1]); });
    packs += 2;
    for (Trial& r : t) {
      if (r.fits()) {
        const int rows = r.rows_used();
        if (rows < o_.resolution) fit_capacity = std::max(fit_capacity, r.total_area * double(o_.resolution) / double(rows));
        if (r.density > lo_d) {
          lo_d = r.density;
          fitted = std::move(r);
        }
      } else {
        failures.push_back({r.density, r.placed_area});
      }
    }
    if (auto c = check_progress("atlas: pack", std::min(1.0, double(round + 1) / 4.0)); !c) return c.error();
  }
}

// Refinement: densities 0.5%, 1%, … above the search's result (ten steps at most), each with the harder
// fit test, until one fails. A step passes when one of two orders fits (fit_in_order: tallest first, then
// largest box first); the first that fits is its packing. The orders' tests are tasks taken, lowest step
// first, by as many workers as there are threads: a step's second order once its first has failed, else
// the first order of the next step not started — so a second worker tries the next density while the
// first finishes this one (most steps pass in their first order), and tasks above a failed step stop.
// Where every failure of the search came among the largest charts (prefix_decides_), the tests place only
// those, and the highest step that passes is finished: when its small charts find no room after all, that
// step is tested again packed whole, then the one below, and so on; a worker that would start a step
// while the step below is down to its second order finishes that candidate instead (it is the result
// when that step fails, as it mostly does then). Which steps pass, and so the result, does not depend on
// the thread count (only the packings tried do). Pages of thousands of charts are left as they are:
// there the padding, not the order, decides what fits, and each packing is costly.
void AtlasBuilder::refine_density(PackResult& best, double& density, std::size_t& packs) const {
  if (o_.pack_retries <= 0 || charts_.size() > kMaxRefinedCharts) return;
  constexpr int kSteps = 10;
  enum State { unstarted, running, fitted, failed };
  struct Step {
    double density = 0.0;
    std::vector<Footprint> fps;  // made by its first order's task
    State state[2] = {unstarted, unstarted};
    Trial result[2];
    bool finishing = false;  // its candidate taken to be finished (order 2 below)
  };
  std::vector<Step> steps(kSteps + 1);  // 1 … kSteps
  for (int k = 1; k <= kSteps; ++k) steps[std::size_t(k)].density = (k == 1 ? density : steps[std::size_t(k) - 1].density) * 1.005;
  std::mutex mutex;
  std::atomic<int> first_failed{kSteps + 1};
  std::atomic<std::size_t> tried{0};
  auto passes = [&](int k) { return steps[std::size_t(k)].state[0] == fitted || steps[std::size_t(k)].state[1] == fitted; };
  auto next_task = [&](int& k, int& order) {
    std::lock_guard<std::mutex> lock(mutex);
    for (int j = 1; j <= kSteps && j < first_failed.load(); ++j) {
      Step& s = steps[std::size_t(j)];
      if (s.state[0] == unstarted) {
        // Rather than try step j while step j − 1 is down to its second order (likely to fail), finish
        // the candidate of the highest step below that passed with all those under it (order 2): the
        // result, when step j − 1 fails.
        if (j > 1 && steps[std::size_t(j) - 1].state[0] == failed && steps[std::size_t(j) - 1].state[1] == running) {
          int h = 0;
          while (h + 1 < j - 1 && passes(h + 1)) ++h;
          if (h >= 1 && !steps[std::size_t(h)].finishing) {
            steps[std::size_t(h)].finishing = true, k = h, order = 2;
            return true;
          }
        }
        s.state[0] = running, k = j, order = 0;
        return true;
      }
      if (s.state[0] == failed && s.state[1] == unstarted) {
        s.state[1] = running, k = j, order = 1;
        return true;
      }
    }
    return false;
  };
  // One order's test of a step: packed as far as `prefix` says, or whole.
  auto test = [&](const Step& s, std::vector<Footprint>& fps, int order, bool prefix, Trial& out, auto&& cancelled) {
    return fit_in_order(fps, order == 0 ? packing_order(fps) : area_order(fps), s.density, prefix, out, tried, cancelled);
  };
  auto run_task = [&](int k, int order) {
    Step& s = steps[std::size_t(k)];
    if (order == 2) {  // a passed step's candidate, to the end (tested again below when it fails)
      Trial& t = s.result[s.state[0] == fitted ? 0 : 1];
      advance(t, t.order.size());
      return;
    }
    bool ok = false;
    Trial r;
    const bool page_holds = order == 1 || charts_fit(s.density, o_.resolution, o_.resolution);
    if (page_holds) {
      if (order == 0) s.fps = trial_footprints(s.density);
      ok = test(s, s.fps, order, prefix_decides_, r, [&] { return first_failed.load() < k; });
    }
    std::lock_guard<std::mutex> lock(mutex);
    s.state[order] = ok ? fitted : failed;
    s.result[order] = std::move(r);
    if (!page_holds) s.state[1] = failed;
    if (s.state[0] == failed && s.state[1] == failed && k < first_failed.load()) first_failed.store(k);
  };
  const int workers = std::clamp(threads(), 1, 4);
  tbb::parallel_for(0, workers, [&](int) {
    for (int k = 0, order = 0; next_task(k, order);) run_task(k, order);
  });
  int passed = 0;  // steps 1 … passed passed
  while (passed < kSteps && passes(passed + 1)) ++passed;
  // The highest step that passed, finished; if its small charts find no room, tested again packed whole.
  for (int k = passed; k >= 1; --k) {
    Step& s = steps[std::size_t(k)];
    Trial& t = s.result[s.state[0] == fitted ? 0 : 1];
    advance(t, t.order.size());
    bool ok = t.fits();
    for (int order = 0; order < 2 && !ok; ++order) ok = test(s, s.fps, order, false, t, [] { return false; });
    if (ok) {
      best = std::move(t).result(o_.resolution);
      density = s.density;
      break;
    }
  }
  packs += tried.load();
}

Result<Atlas> AtlasBuilder::run() {
  Atlas atlas;
  atlas.padding = o_.padding;
  const auto start = Clock::now();
  auto t0 = start;

  // --- weld ------------------------------------------------------------------------------------------------
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& m : meshes_)
    for (const auto& p : m.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double diag = lo.x <= hi.x ? glm::length(hi - lo) : 1.0;
  welded_.resize(meshes_.size());
  fit_scale_.assign(meshes_.size(), 1.0);
  const double hard = double(o_.hard_angle_degrees) * M_PI / 180.0;
  tbb::parallel_for(std::size_t(0), meshes_.size(), [&](std::size_t m) {
    welded_[m] = weld(meshes_[m], double(o_.weld_tolerance) * diag, hard);
  });
  atlas.stats.seconds_weld = seconds_since(t0);
  if (auto r = check_progress("atlas: segment", 0.0); !r) return r.error();

  // --- segment, unfold, pack ------------------------------------------------------------------------------
  // Two segmentations: kSegmentations[0] is used alone at a fixed density; with --resolution the second is
  // made too (where it differs), both are searched, and the one that fits the page at the higher density
  // is refined and kept. Region growing on curved meshes is chaotic in the bonus: one value gives spot a
  // ragged chart the other does not, another gives the teapot one (bench/atlas). Above kMaxRefinedCharts
  // charts the second is not made: there the padding, not the charts' borders, decides what fits.
  const std::size_t variants = o_.resolution > 0 && !meshes_.empty() ? std::size(kSegmentations) : 1;
  std::vector<ChartSet> sets(variants);
  std::vector<std::vector<std::vector<std::uint32_t>>> segmentation(variants);
  std::vector<std::vector<std::uint32_t>> chart_count(variants, std::vector<std::uint32_t>(meshes_.size()));
  // Both segmentations side by side (the meshes of each in parallel too): the second is often the same,
  // or not needed, but then it cost a core that would have idled.
  t0 = Clock::now();
  for (auto& per_mesh : segmentation) per_mesh.resize(meshes_.size());
  tbb::parallel_for(std::size_t(0), variants * meshes_.size(), [&](std::size_t i) {
    const std::size_t v = i / meshes_.size(), m = i % meshes_.size();
    chart_count[v][m] = segment(welded_[m], o_, kSegmentations[v], segmentation[v][m]);
  });
  atlas.stats.seconds_segment += seconds_since(t0);
  for (std::size_t v = 0; v < variants; ++v) {
    if (v > 0 && (sets[0].charts.size() > kMaxRefinedCharts || segmentation[v] == segmentation[0])) {
      sets.resize(v);  // the same charts, or too many for the borders to matter: nothing to compare
      break;
    }
    if (auto r = check_progress("atlas: unfold", 0.0); !r) return r.error();
    t0 = Clock::now();
    sets[v] = unfold_all(segmentation[v], chart_count[v]);
    atlas.stats.seconds_unfold += seconds_since(t0);
  }
  if (auto r = check_progress("atlas: pack", 0.0); !r) return r.error();

  t0 = Clock::now();
  PackResult best;
  double density = o_.texel_density;
  if (sets[0].charts.empty()) {
    use(std::move(sets[0]));
    best.ok = true;
    best.width = best.height = 4;
    best.pages = 1;
  } else if (o_.resolution > 0) {
    std::size_t winner = 0;
    std::vector<ChartSet> searched(sets.size());
    RefinedAhead ahead;
    for (std::size_t v = 0; v < sets.size(); ++v) {
      use(std::move(sets[v]));
      double d = 0.0;
      PackResult r;
      // With one chart set the refinement follows this search at once: it may start beside its last packing.
      if (auto ok = search_density(r, d, atlas.stats.packs, v == 0 ? 0.0 : density, sets.size() == 1 ? &ahead : nullptr); !ok)
        return ok.error();
      if (v == 0 || d > density) {
        winner = v;
        density = d;
        best = std::move(r);
      }
      searched[v] = take();
    }
    use(std::move(searched[winner]));
    if (ahead.from > 0.0 && ahead.from == density) {
      if (ahead.refined != density) best = std::move(ahead.result), density = ahead.refined;
    } else {
      refine_density(best, density, atlas.stats.packs);
    }
  } else {
    use(std::move(sets[0]));
    fit_meshes_to_pages(density, atlas.warnings);
    for (int attempt = 0;; ++attempt) {
      auto r = pack_at_density(density);
      ++atlas.stats.packs;
      if (!r) return r.error();
      if (r->ok) {
        best = std::move(*r);
        break;
      }
      // The chosen packer did not fit what the kd-tree fitted: 5% less for that mesh, and again.
      fit_scale_[r->failed_mesh] *= 0.95;
      if (attempt == 40) return Error{ErrorCode::internal, "atlas: could not fit a mesh on one page"};
    }
  }
  atlas.stats.splits = splits_;
  atlas.stats.seconds_pack = seconds_since(t0);
  report(o_.progress, "atlas: pack", 1.0);

  atlas.width = best.width;
  atlas.height = best.height;
  atlas.pages = best.pages;
  atlas.texel_density = density;

  // --- outputs --------------------------------------------------------------------------------------------------
  atlas.meshes.resize(meshes_.size());
  atlas.charts.resize(charts_.size());
  // Per mesh: the chart and local vertex of each welded vertex of each chart.
  std::vector<std::vector<std::size_t>> charts_of_mesh(meshes_.size());
  for (std::size_t c = 0; c < charts_.size(); ++c) {
    const auto& uc = charts_[c];
    Chart& ch = atlas.charts[c];
    ch.mesh = uc.mesh;
    ch.page = best.placement.empty() ? 0 : best.placement[c].page;
    ch.x = best.placement[c].x;
    ch.y = best.placement[c].y;
    ch.width = best.footprints[c].width;
    ch.height = best.footprints[c].height;
    ch.triangles = uc.faces.size();
    ch.area = uc.area;
    ch.projected = uc.projected;
    charts_of_mesh[uc.mesh].push_back(c);
    (uc.projected ? atlas.stats.planar_charts : atlas.stats.lscm_charts) += 1;
  }
  atlas.stats.charts = charts_.size();
  const glm::dvec2 page_size(atlas.width, atlas.height);
  // Each mesh's outputs and the UV figures, beside the recount of overlaps and padding on the pages.
  auto mesh_outputs = [&](std::size_t m) {
    const WeldedMesh& w = welded_[m];
    MeshAtlas& out = atlas.meshes[m];
    const std::size_t nt = w.tris.size();
    out.indices.resize(nt * 3);
    out.chart.assign(nt, kNone);
    out.page = charts_of_mesh[m].empty() ? 0 : atlas.charts[charts_of_mesh[m][0]].page;
    out.texel_density = density * mesh_scale(int(m));
    // Each face corner's page UV, and a UV for every welded vertex that is in a chart (for degenerate
    // triangles).
    std::vector<std::uint32_t> face_chart(nt, kNone);
    std::vector<glm::dvec2> corner_uv(nt * 3), welded_uv(w.positions.size(), glm::dvec2(-1.0));
    for (std::size_t c : charts_of_mesh[m]) {
      const auto& uc = charts_[c];
      const Footprint& fp = best.footprints[c];
      const glm::dvec2 origin(best.placement[c].x, best.placement[c].y);
      for (std::size_t v = 0; v < uc.vertices.size(); ++v)
        if (welded_uv[uc.vertices[v]].x < 0.0) welded_uv[uc.vertices[v]] = (origin + fp.uv[v]) / page_size;
      for (std::size_t i = 0; i < uc.faces.size(); ++i) {
        const std::uint32_t f = uc.faces[i];
        face_chart[f] = std::uint32_t(c);
        for (int k = 0; k < 3; ++k) corner_uv[3 * f + k] = (origin + fp.uv[std::size_t(uc.corners[i][k])]) / page_size;
      }
    }
    // Output vertices: one per (chart, input vertex), in order of first use; those of one input vertex
    // are chained (a vertex lies in a chart or a few).
    std::vector<std::uint32_t> first_of(meshes_[m].positions.size(), kNone), next_of, vertex_chart;
    for (std::size_t t = 0; t < nt; ++t) {
      const std::uint32_t c = face_chart[t];
      out.chart[t] = c;
      glm::dvec2 point(0.0);  // a degenerate triangle collapses onto one UV that a chart already uses
      if (c == kNone) {
        for (int k = 0; k < 3; ++k)
          if (welded_uv[w.tris[t][k]].x >= 0.0) {
            point = welded_uv[w.tris[t][k]];
            break;
          }
      }
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t input = meshes_[m].indices[3 * t + k];
        std::uint32_t id = kNone;
        if (c != kNone)
          for (id = first_of[input]; id != kNone && vertex_chart[id] != c; id = next_of[id]) {
          }
        if (id == kNone) {
          id = std::uint32_t(out.vertex_ref.size());
          out.vertex_ref.push_back(input);
          out.uv.emplace_back(glm::vec2(c == kNone ? point : corner_uv[3 * t + k]));
          vertex_chart.push_back(c);
          next_of.push_back(kNone);
          if (c != kNone) next_of[id] = first_of[input], first_of[input] = id;
        }
        out.indices[3 * t + k] = id;
      }
    }
  };
  tbb::parallel_invoke(
      [&] {
        tbb::parallel_for(std::size_t(0), meshes_.size(), mesh_outputs);
        compute_uv_stats(atlas, meshes_, welded_);
      },
      [&] { count_page_faults(atlas, best.footprints); });
  atlas.stats.seconds_atlas = seconds_since(start);
  return atlas;
}

}  // namespace

Result<Atlas> build_atlas(std::span<const MeshInput> meshes, const AtlasOptions& options) {
  if (options.padding < 0 || options.padding > 64) return Error{ErrorCode::usage, "--padding must be between 0 and 64"};
  if (options.max_size < 16 || options.max_size > 16384) {
    return Error{ErrorCode::usage, "--max-size must be between 16 and 16384"};
  }
  if (options.pack_retries < 0 || options.pack_retries > 64) {
    return Error{ErrorCode::usage, "--pack-retries must be between 0 and 64"};
  }
  if (options.resolution < 0 || options.resolution > 16384) {
    return Error{ErrorCode::usage, "--resolution must be between 16 and 16384"};
  }
  if (options.resolution == 0 && !(options.texel_density > 0.0f && std::isfinite(options.texel_density))) {
    return Error{ErrorCode::usage, "--texel-density must be a positive number"};
  }
  if (!(options.hard_angle_degrees > 0.0f && options.hard_angle_degrees <= 180.0f) ||
      !(options.max_cone_degrees > 0.0f && options.max_cone_degrees < 90.0f)) {
    return Error{ErrorCode::usage, "angles must be in (0, 180] (hard edges) and (0, 90) (chart cone)"};
  }
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    if (!(meshes[m].texel_scale > 0.0f && std::isfinite(meshes[m].texel_scale))) {
      return Error{ErrorCode::usage, "mesh " + std::to_string(m) + ": texel scale must be positive"};
    }
    for (std::uint32_t i : meshes[m].indices)
      if (i >= meshes[m].positions.size()) return Error{ErrorCode::internal, "atlas: index out of range"};
  }
  AtlasBuilder builder(meshes, options);
  return builder.run();
}

}  // namespace kiln::atlas
