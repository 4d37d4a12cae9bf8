// Packing one page at one density: every chart rasterized to its footprint, then placed in order by the
// chosen packer until one finds no room. Pure: the same charts, density and options give the same
// packing, whatever the thread count (charts are rasterized in parallel into their own slots).
#include <algorithm>
#include <numeric>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

// A hash of a footprint's shape (its column runs) that it shares with its half turn: alike footprints,
// either way up, hash alike.
std::uint64_t shape_hash(const Footprint& fp) {
  auto mix = [](std::uint64_t h, std::uint64_t v) { return (h ^ v) * 0x100000001b3ull; };
  auto hash = [&](const ColumnRuns& runs) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (int x = 0; x < runs.width(); ++x) {
      for (const RowRun& r : runs.column(x)) h = mix(h, std::uint64_t(r.lo) << 32 | std::uint32_t(r.hi));
      h = mix(h, 0xffffffffull);
    }
    return h;
  };
  return std::min(hash(fp.texels), hash(half_turn(fp.texels, fp.height)));
}

double padded_area(const Footprint& fp, int padding) {
  return double(fp.width + padding) * double(fp.height + padding);
}

}  // namespace

bool boxes_fit(const ChartSet& charts, double density, int width, int height) {
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    const double scale = density * charts.scale[c];
    if (charts.extent[c].x * scale + 1.0 > double(width) || charts.extent[c].y * scale + 1.0 > double(height))
      return false;
  }
  return true;
}

std::vector<Footprint> footprints_at(const ChartSet& charts, double density) {
  std::vector<Footprint> fps(charts.charts.size());
  tbb::parallel_for(std::size_t(0), fps.size(), [&](std::size_t c) {
    fps[c] = rasterize(charts.charts[c], charts.angle[c], density * charts.scale[c]);
  });
  return fps;
}

// Tallest first (the horizon packer's order), wider first, then alike shapes together (either way up;
// groups in order of their first chart), then by index: the horizon packer's memo reuses the work of
// placing a shape for the next chart of the same shape.
std::vector<std::size_t> packing_order(const std::vector<Footprint>& fps) {
  std::vector<std::size_t> order(fps.size()), group(fps.size());
  std::unordered_map<std::uint64_t, std::size_t> first;  // shape hash → its first chart
  for (std::size_t c = 0; c < fps.size(); ++c) group[c] = first.try_emplace(shape_hash(fps[c]), c).first->second;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (fps[a].height != fps[b].height) return fps[a].height > fps[b].height;
    if (fps[a].width != fps[b].width) return fps[a].width > fps[b].width;
    return group[a] < group[b];
  });
  return order;
}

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

PagePacking pack_in_order(std::vector<Footprint> fps, const std::vector<std::size_t>& order, int side,
                          const AtlasOptions& options, double stop_at) {
  PagePacking p;
  p.width = p.height = side;
  p.pages = 1;
  p.order = order;
  p.placement.assign(fps.size(), Placement{});
  for (const Footprint& fp : fps) p.total_area += padded_area(fp, options.padding);
  auto packer = make_packer(options.packer, side, side);
  p.fits = true;
  for (std::size_t c : order) {
    if (stop_at < 1.0 && p.placed_area >= stop_at * p.total_area) {
      p.fits = false;
      break;
    }
    if (!packer->try_place(fps[c], options.padding, p.placement[c])) {
      p.fits = false;
      p.failed_chart = c;
      break;
    }
    p.placement[c].page = 0;
    p.placed_area += padded_area(fps[c], options.padding);
  }
  p.footprints = std::move(fps);
  return p;
}

PagePacking pack_page(const ChartSet& charts, double density, const AtlasOptions& options) {
  if (!boxes_fit(charts, density, options.resolution, options.resolution)) return {};  // nothing placed
  std::vector<Footprint> fps = footprints_at(charts, density);
  const std::vector<std::size_t> order = packing_order(fps);
  return pack_in_order(std::move(fps), order, options.resolution, options);
}

void finish(PagePacking& packing) {
  for (std::size_t c = 0; c < packing.footprints.size(); ++c)
    if (packing.placement[c].turned) turn_half(packing.footprints[c]);
}

}  // namespace kiln::atlas::detail
