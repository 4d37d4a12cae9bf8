// build_atlas(): the options checked, then the stages in order, one file each — weld, segment, unfold,
// pack, outputs and measure. Stages run in parallel inside (TBB) but collect their results in a fixed
// order, so the atlas does not depend on the thread count.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "internal.h"

namespace kiln::atlas {

std::string_view to_string(Packer packer) { return packer == Packer::kdtree ? "kdtree" : "horizon"; }

namespace {

using namespace detail;
using Clock = std::chrono::steady_clock;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// "FIELD must be RULE (got VALUE)": the AtlasOptions field by its name, for the caller to map to its
// own words (the command line's flags).
Error invalid(const char* field, const std::string& rule, double got) {
  return Error{ErrorCode::usage, std::string(field) + " must be " + rule + " (got " + number(got) + ")"};
}

Result<void> check_range(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) return invalid(field, "between " + number(lo) + " and " + number(hi), value);
  return {};
}

Result<void> check_options(const AtlasOptions& o) {
  for (const auto& r : {check_range("padding", o.padding, 0, 64), check_range("max_size", o.max_size, 16, 16384),
                        check_range("pack_retries", o.pack_retries, 0, 64)})
    if (!r) return r;
  if (o.resolution != 0 && !(o.resolution >= 16 && o.resolution <= 16384))
    return invalid("resolution", "0 (off) or between 16 and 16384", o.resolution);
  if (o.resolution == 0 && !(o.texel_density > 0.0f && std::isfinite(o.texel_density)))
    return invalid("texel_density", "a positive number", o.texel_density);
  if (!(o.hard_angle_degrees > 0.0f && o.hard_angle_degrees <= 180.0f))
    return invalid("hard_angle_degrees", "in (0, 180]", o.hard_angle_degrees);
  if (!(o.max_cone_degrees > 0.0f && o.max_cone_degrees < 90.0f))
    return invalid("max_cone_degrees", "in (0, 90)", o.max_cone_degrees);
  if (!(o.max_chart_area >= 0.0f && std::isfinite(o.max_chart_area)))
    return invalid("max_chart_area", "0 (unlimited) or a positive number", o.max_chart_area);
  if (!(o.max_chart_size >= 0.0f && std::isfinite(o.max_chart_size)))
    return invalid("max_chart_size", "0 (unlimited) or a positive number", o.max_chart_size);
  if (o.relocation_iterations < 0) return invalid("relocation_iterations", "0 or more", o.relocation_iterations);
  if (!(o.weld_tolerance >= 0.0f && std::isfinite(o.weld_tolerance)))
    return invalid("weld_tolerance", "0 or a positive number", o.weld_tolerance);
  return {};
}

Result<void> check_meshes(std::span<const MeshInput> meshes) {
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    if (!(meshes[m].texel_scale > 0.0f && std::isfinite(meshes[m].texel_scale)))
      return invalid("texel_scale", "a positive number in mesh " + std::to_string(m), meshes[m].texel_scale);
    for (std::uint32_t i : meshes[m].indices)
      if (i >= meshes[m].positions.size()) return Error{ErrorCode::internal, "atlas: index out of range"};
  }
  return {};
}

// Seconds since `t`, and `t` moved to now.
double lap(Clock::time_point& t) {
  const auto now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

Result<void> stage(const AtlasOptions& o, const char* name) {
  if (!report(o.progress, name, 0.0)) return Error{ErrorCode::cancelled, "atlas: cancelled"};
  return {};
}

}  // namespace

Result<Atlas> build_atlas(std::span<const MeshInput> meshes, const AtlasOptions& options) {
  if (auto valid = check_options(options); !valid) return valid.error();
  if (auto valid = check_meshes(meshes); !valid) return valid.error();
  const auto start = Clock::now();
  auto t = start;
  Atlas atlas;
  atlas.padding = options.padding;

  const std::vector<WeldedMesh> welded = weld_meshes(meshes, options);
  atlas.stats.seconds_weld = lap(t);

  if (auto go_on = stage(options, "atlas: segment"); !go_on) return go_on.error();
  const std::vector<Segmentation> segmentations = segment_meshes(welded, options);
  atlas.stats.seconds_segment = lap(t);

  if (auto go_on = stage(options, "atlas: unfold"); !go_on) return go_on.error();
  std::vector<ChartSet> chart_sets;
  for (const Segmentation& s : segmentations) chart_sets.push_back(unfold_charts(welded, s, meshes, options));
  atlas.stats.seconds_unfold = lap(t);

  if (auto go_on = stage(options, "atlas: pack"); !go_on) return go_on.error();
  auto packed = pack_charts(chart_sets, meshes, options, atlas.warnings);
  if (!packed) return packed.error();
  atlas.stats.seconds_pack = lap(t);
  report(options.progress, "atlas: pack", 1.0);

  write_outputs(atlas, meshes, welded, chart_sets[0], *packed);
  measure(atlas, meshes, welded, packed->packing.footprints);
  atlas.stats.seconds_atlas = std::chrono::duration<double>(Clock::now() - start).count();
  return atlas;
}

}  // namespace kiln::atlas
