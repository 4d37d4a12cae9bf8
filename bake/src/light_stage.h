// Private to kiln::bake: stages 3 (validity) and 4 (light) over every covered texel, in two ways —
// path tracing every sample to its end (BakeOptions::indirect == path, path_stage.cpp), or a direct pass
// and bounce passes that end their rays at the previous pass's lightmap, each texel sampled until its
// noise is under the target (indirect == cache, cache_stage.cpp).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "kiln/bake/bake.h"
#include "kiln/core/result.h"
#include "kiln/core/sampling.h"
#include "raster.h"
#include "tracer.h"

namespace kiln::bake::detail {

class Integrator;
class Gatherer;

// What both stages fill: the pages' texels (state, direct, indirect, irradiance, ao, position, normal),
// each point's validity (1 valid, 0 inside geometry, 2 cut off from its texel's centre by geometry),
// rays, and the stats of their passes.
struct LightStage {
  const Tracer& tracer;
  const std::vector<PageTexels>& texels;
  std::vector<Page>& pages;
  const BakeOptions& options;
  BakeStats& stats;
  std::vector<std::vector<char>> point_valid;
  std::atomic<std::uint64_t> closest_rays{0}, shadow_rays{0};
  std::uint64_t rays_at_last_stage = 0;

  LightStage(const Tracer& tracer, const std::vector<PageTexels>& t, std::vector<Page>& p, const BakeOptions& o,
             BakeStats& s);
  // Sets the texel's state, position and normal from its valid points; false when it has none.
  bool settle_texel(std::uint32_t page, std::uint32_t k);
  // Of the texel's points valid so far, marks 2 those that geometry separates from its first valid point
  // (the most central): a texel that spans a wall keeps one side.
  void keep_one_side(std::uint32_t page, std::uint32_t k, RayCount& rays);
  // Fills every page's regions once the points' validity is known.
  void find_regions();
  // Records the seconds since `start` as the time of stage `name`; with `traces`, its time and the rays
  // traced since the last stage count in BakeStats::trace_seconds and trace_rays.
  void timed(const char* name, std::chrono::steady_clock::time_point start, bool traces = true);
};

// The sampler stream of point j of a texel: independent of everything else baked.
inline std::uint32_t point_stream(std::uint32_t page, std::uint32_t texel, std::uint32_t point) {
  return sampling::hash_combine(sampling::hash_combine(sampling::hash(page), texel), point);
}

// Each fails with ErrorCode::cancelled when the progress callback asks to stop.
Result<void> light_by_paths(LightStage& stage, const Integrator& integrator);
// texel_size: metres (for the filter of each pass's lightmap).
Result<void> light_by_cache(LightStage& stage, const Gatherer& gatherer, float texel_size);

}  // namespace kiln::bake::detail
