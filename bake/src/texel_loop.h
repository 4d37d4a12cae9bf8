// Private to kiln::bake: the parallel loop over the covered texels of every page, with progress.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "kiln/core/progress.h"
#include "raster.h"
#include "tracer.h"

namespace kiln::bake::detail {

// Runs body(page, k, rays, keep_going) over every covered texel of every page in tiles, in parallel;
// reports `stage` progress after each tile and whenever the body calls keep_going() (long texels), and
// stops early when the callback asks to. Returns false when cancelled.
template <class Body>
bool for_each_texel(const std::vector<PageTexels>& pages, const ProgressFn& progress, std::string_view stage,
                    std::atomic<std::uint64_t>& closest_rays, std::atomic<std::uint64_t>& shadow_rays, Body body) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> tiles;  // (page, first texel)
  constexpr std::uint32_t kTile = 64;
  std::size_t total = 0;
  for (std::uint32_t p = 0; p < pages.size(); ++p) {
    for (std::uint32_t k = 0; k < pages[p].texel.size(); k += kTile) tiles.push_back({p, k});
    total += pages[p].texel.size();
  }
  std::atomic<bool> stop{!report(progress, stage, 0.0)};
  std::atomic<std::size_t> done{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    set_flush_denormals();
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      if (stop.load(std::memory_order_relaxed)) return;
      const auto [p, first] = tiles[t];
      const std::uint32_t last = std::min<std::uint32_t>(first + kTile, std::uint32_t(pages[p].texel.size()));
      RayCount local_rays;
      const std::function<bool()> keep_going = [&] {
        if (stop.load(std::memory_order_relaxed)) return false;
        if (!report(progress, stage, double(done.load()) / double(std::max<std::size_t>(total, 1)))) stop = true;
        return !stop.load();
      };
      for (std::uint32_t k = first; k < last && !stop.load(std::memory_order_relaxed); ++k)
        body(p, k, local_rays, keep_going);
      closest_rays.fetch_add(local_rays.closest, std::memory_order_relaxed);
      shadow_rays.fetch_add(local_rays.shadow, std::memory_order_relaxed);
      const std::size_t now = done.fetch_add(last - first) + (last - first);
      if (!report(progress, stage, double(now) / double(std::max<std::size_t>(total, 1)))) stop = true;
    }
  });
  return !stop.load();
}

}  // namespace kiln::bake::detail
