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
constexpr int kMaxTrials = 40;
constexpr double kFirstTrial = 0.8;   // of the bound: padding and the charts' shapes waste some room
constexpr int kRefineSteps = 10;
constexpr double kRefineStep = 1.005;
// Above this many charts the refinement is left out: there the padding, not the order, decides what
// fits, and each packing is costly.
constexpr std::size_t kMaxRefinedCharts = 2000;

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

// The footprints in this order on one page; a chart that finds no room moves to the front and the page
// is packed again, up to pack_retries times (a chart that no longer fits late in the order often fits
// early, the small charts after it filling what it leaves). Whether one of the packings fitted.
bool fits_with_retries(const std::vector<Footprint>& fps, std::vector<std::size_t> order,
                       const AtlasOptions& options, PagePacking& out, std::size_t& packs) {
  for (int attempt = 0; attempt <= options.pack_retries; ++attempt) {
    PagePacking p = pack_in_order(fps, order, options.resolution, options);
    ++packs;
    if (p.fits) {
      out = std::move(p);
      return true;
    }
    if (order.front() == p.failed_chart) return false;  // the same order again would fail the same way
    const auto it = std::find(order.begin(), order.end(), p.failed_chart);
    std::rotate(order.begin(), it, it + 1);
  }
  return false;
}

}  // namespace

Result<DensityFit> search_density(const ChartSet& charts, const AtlasOptions& options, double above) {
  DensityFit best;
  double failed = density_bound(charts, options.resolution);  // the lowest failure
  double trial = above > 0.0 ? above * kTolerance : failed * kFirstTrial;
  for (int k = 0; k < kMaxTrials && trial > 0.0 && std::isfinite(trial); ++k) {
    PagePacking p = pack_page(charts, trial, options);
    ++best.packs;
    const double next_down = step_down(trial, p, k);
    if (p.fits) {
      best.density = trial;
      best.packing = std::move(p);
    } else {
      failed = trial;
      if (above > 0.0 && best.density == 0.0) return best;  // nothing above `above`
    }
    if (best.density > 0.0 && failed <= best.density * kTolerance) return best;
    if (!report(options.progress, "atlas: pack", std::min(1.0, double(k + 1) / 10.0)))
      return Error{ErrorCode::cancelled, "atlas: cancelled"};
    trial = best.density > 0.0 ? std::sqrt(best.density * failed) : next_down;
  }
  if (best.density > 0.0) return best;
  return does_not_fit(charts, options);
}

DensityFit refine_density(const ChartSet& charts, const AtlasOptions& options, DensityFit fit) {
  if (options.pack_retries <= 0 || charts.charts.size() > kMaxRefinedCharts) return fit;
  double density = fit.density;
  for (int step = 0; step < kRefineSteps; ++step) {
    density *= kRefineStep;
    if (!boxes_fit(charts, density, options.resolution, options.resolution)) break;
    const std::vector<Footprint> fps = footprints_at(charts, density);
    PagePacking p;
    if (!fits_with_retries(fps, packing_order(fps), options, p, fit.packs) &&
        !fits_with_retries(fps, area_order(fps), options, p, fit.packs))
      break;
    fit.density = density;
    fit.packing = std::move(p);
  }
  return fit;
}

}  // namespace kiln::atlas::detail
