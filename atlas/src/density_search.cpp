// With a resolution: the largest texel density at which every chart fits one resolution² page.
//
// Whether a density fits is known only by packing the page, and it is not monotonic near the limit (a
// packing can fail where a slightly denser one fits), so the search is a bracket: a failure above, a fit
// below, narrowed by bisection until they are within kTolerance. The density at which the charts' own
// area fills the page is a failure by construction (footprints are larger than the charts); the first
// trial is below it, and until something fits each failure steps down by the square root of the share
// of the padded chart area that it placed. An optional refinement then tries a few densities just above
// the result with other chart orders.
#include <algorithm>
#include <cmath>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

constexpr double kTolerance = 1.003;  // the bracket's final ratio, failure / fit
// Pages of more charts than this: the bracket closes at 1% (the packings are costly, and with that
// many small charts the fit changes little over it), and there is no refinement (there the padding,
// not the order, decides what fits).
constexpr std::size_t kManyCharts = 2000;
constexpr double kManyChartsTolerance = 1.01;
constexpr int kMaxTrials = 40;
constexpr double kFirstTrial = 0.8;  // of the bound: padding and the charts' shapes waste some room
constexpr int kRefineSteps = 10;
constexpr double kRefineStep = 1.005;
constexpr double kLargestShare = 0.95;  // of the padded box area: "the largest charts"
// Repackings per order where failures came anywhere in the order: each is a whole, costly packing, and
// with charts of many similar sizes one chart moved to the front rarely changes what fits.
constexpr int kWholeRetries = 1;

// The density at which the charts' own area fills the page: an upper bound.
double density_bound(const ChartSet& charts, int resolution) {
  double area = 0.0;
  for (std::size_t c = 0; c < charts.charts.size(); ++c)
    area += charts.charts[c].area * charts.scale[c] * charts.scale[c];
  return double(resolution) / std::sqrt(std::max(area, 1e-300));
}

// The next trial while nothing fits: down by √(share of the padded area placed), 3% at least, or by
// half when nothing was placed (a chart larger than the page) and after ten failures.
double step_down(double density, const PagePacking& failed, int trial) {
  const double share = failed.total_area > 0.0 ? failed.placed_area / failed.total_area : 0.0;
  if (share <= 0.0 || trial >= 10) return density * 0.5;
  return density * std::min(0.97, std::sqrt(share));
}

Error does_not_fit(const ChartSet& charts, const AtlasOptions& options) {
  return Error{ErrorCode::bad_input, std::to_string(charts.charts.size()) + " charts do not fit one " +
                                         std::to_string(options.resolution) + "² page with padding " +
                                         std::to_string(options.padding) + " even at a tiny texel density"};
}

// How far a refinement step's packings must get: every chart, or the largest charts (those that hold
// kLargestShare of the padded box area, first in packing order).
enum class Test { whole, largest };

bool passes(const PagePacking& p, Test test) {
  return p.fits || (test == Test::largest && p.total_area > 0.0 && p.placed_area >= kLargestShare * p.total_area);
}

// The footprints in this order on one page; a chart that finds no room moves to the front and the page
// is packed again, up to pack_retries times (kWholeRetries for Test::whole; a chart that no longer
// fits late in the order often fits early, the small charts after it filling what it leaves), each
// attempt starting from the footprints as the one before left them (turned where it turned them).
// Whether one of the packings passed.
bool passes_with_retries(std::vector<Footprint> fps, std::vector<std::size_t> order, const AtlasOptions& options,
                         Test test, PagePacking& out, std::size_t& packs) {
  // What an attempt starts from; packing is deterministic, so once a start comes round again every
  // attempt after it fails as before.
  using Start = std::pair<std::vector<std::size_t>, std::vector<bool>>;
  std::vector<Start> seen;
  std::vector<bool> turned(fps.size(), false);
  const int retries = test == Test::whole ? std::min(options.pack_retries, kWholeRetries) : options.pack_retries;
  for (int attempt = 0; attempt <= retries; ++attempt) {
    if (std::find(seen.begin(), seen.end(), Start{order, turned}) != seen.end()) return false;
    seen.push_back({order, turned});
    PagePacking p = pack_in_order(fps, order, options.resolution, options, test == Test::largest ? kLargestShare : 1.0);
    ++packs;
    if (passes(p, test)) {
      out = std::move(p);
      return true;
    }
    for (std::size_t c = 0; c < fps.size(); ++c)
      if (p.placement[c].turned) turn_half(fps[c]), turned[c] = !turned[c];
    const auto it = std::find(order.begin(), order.end(), p.failed_chart);
    std::rotate(order.begin(), it, it + 1);
  }
  return false;
}

// A refinement step: the charts at this density pass in packing order or, failing that, largest box first.
bool step_passes(const ChartSet& charts, double density, const AtlasOptions& options, Test test, PagePacking& out,
                 std::size_t& packs) {
  if (!boxes_fit(charts, density, options.resolution, options.resolution)) return false;
  const std::vector<Footprint> fps = footprints_at(charts, density);
  return passes_with_retries(fps, packing_order(fps), options, test, out, packs) ||
         passes_with_retries(fps, area_order(fps), options, test, out, packs);
}

}  // namespace

Result<DensityFit> search_density(const ChartSet& charts, const AtlasOptions& options, double above) {
  const double tolerance = charts.charts.size() > kManyCharts ? kManyChartsTolerance : kTolerance;
  DensityFit best;
  double failed = density_bound(charts, options.resolution);  // the lowest failure
  double trial = above > 0.0 ? above * tolerance : failed * kFirstTrial;
  for (int k = 0; k < kMaxTrials && trial > 0.0 && std::isfinite(trial); ++k) {
    PagePacking p = pack_page(charts, trial, options);
    ++best.packs;
    const double next_down = step_down(trial, p, k);
    if (p.fits) {
      best.density = trial;
      best.packing = std::move(p);
    } else {
      failed = trial;
      if (passes(p, Test::largest)) best.largest_charts_decide = false;
      if (above > 0.0 && best.density == 0.0) return best;  // nothing above `above`
    }
    if (best.density > 0.0 && failed <= best.density * tolerance) return best;
    if (!report(options.progress, "atlas: pack", std::min(1.0, double(k + 1) / 10.0)))
      return Error{ErrorCode::cancelled, "atlas: cancelled"};
    trial = best.density > 0.0 ? std::sqrt(best.density * failed) : next_down;
  }
  if (best.density > 0.0) return best;
  return does_not_fit(charts, options);
}

// Where the search's failures all came among the largest charts, a step passes when those fit (the
// small charts mostly find room around them; its packings stop once the largest are placed), and the
// highest step that passed in a row is then packed to the end, or the one below it, and so on;
// elsewhere each step is packed whole, and the first that fails ends the refinement.
DensityFit refine_density(const ChartSet& charts, const AtlasOptions& options, DensityFit fit) {
  if (options.pack_retries <= 0 || charts.charts.size() > kManyCharts) return fit;
  const Test test = fit.largest_charts_decide ? Test::largest : Test::whole;
  std::vector<std::pair<double, PagePacking>> passed;  // by density
  double density = fit.density;
  for (int step = 0; step < kRefineSteps; ++step) {
    density *= kRefineStep;
    PagePacking p;
    if (!step_passes(charts, density, options, test, p, fit.packs)) break;
    passed.emplace_back(density, std::move(p));
  }
  // The highest step that passed: its passing packing finished (the same start, packed to the end),
  // else the step tested again whole, else the one below.
  for (auto it = passed.rbegin(); it != passed.rend(); ++it) {
    PagePacking& p = it->second;
    if (!p.fits) p = pack_in_order(std::move(p.footprints), p.order, options.resolution, options), ++fit.packs;
    if (!p.fits && !step_passes(charts, it->first, options, Test::whole, p, fit.packs)) continue;
    fit.density = it->first;
    fit.packing = std::move(p);
    break;
  }
  return fit;
}

}  // namespace kiln::atlas::detail
