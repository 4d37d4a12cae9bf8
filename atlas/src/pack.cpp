// The pack stage: with a resolution, the density search over each chart set (the segmentations of
// segment_meshes()), the best kept and refined; with a texel density, the pages that density needs.
#include <utility>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

// The chart set (moved to sets[0]) that fits one page at the highest density, and that density.
Result<DensityFit> fit_resolution(std::vector<ChartSet>& sets, const AtlasOptions& options) {
  auto first = search_density(sets[0], options);
  if (!first) return first.error();
  DensityFit best = std::move(*first);
  std::size_t winner = 0, packs = best.packs;
  for (std::size_t v = 1; v < sets.size(); ++v) {
    auto other = search_density(sets[v], options, best.density);
    if (!other) return other.error();
    packs += other->packs;
    if (other->density > best.density) best = std::move(*other), winner = v;
  }
  std::swap(sets[0], sets[winner]);
  best.packs = packs;  // every search's; the refinement adds its own
  return refine_density(sets[0], options, std::move(best));
}

}  // namespace

Result<PackedAtlas> pack_charts(std::vector<ChartSet>& sets, std::span<const MeshInput> meshes,
                                const AtlasOptions& options, std::vector<std::string>& warnings) {
  PackedAtlas out;
  std::vector<double> mesh_fit(meshes.size(), 1.0);
  if (sets[0].charts.empty()) {
    out.packing.fits = true;
    out.packing.width = out.packing.height = 4;
    out.packing.pages = 1;
    out.density = options.texel_density;
  } else if (options.resolution > 0) {
    auto fit = fit_resolution(sets, options);
    if (!fit) return fit.error();
    out.packing = std::move(fit->packing);
    out.density = fit->density;
    out.packs = fit->packs;
  } else {
    auto packed = pack_at_texel_density(sets[0], meshes, options, warnings);
    if (!packed) return packed.error();
    out.packing = std::move(packed->packing);
    out.density = options.texel_density;
    out.packs = 1;
    mesh_fit = std::move(packed->mesh_fit);
  }
  finish(out.packing);
  for (std::size_t m = 0; m < meshes.size(); ++m)
    out.mesh_density.push_back(out.density * double(meshes[m].texel_scale) * mesh_fit[m]);
  return out;
}

}  // namespace kiln::atlas::detail
