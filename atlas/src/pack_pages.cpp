// With a texel density: the smallest square page (a multiple of 4) that holds every chart, else several
// max_size pages with every mesh's charts together on one page (a primitive has one lightmap). A mesh
// too large for one page gets the largest density at which it fits, with a warning.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <tbb/parallel_for.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

int round4(double v) { return int(std::ceil(v / 4.0)) * 4; }

// Sets the density multiplier of mesh m's charts: its texel_scale times `fit`.
void set_mesh_fit(ChartSet& charts, std::span<const MeshInput> meshes, int m, double fit) {
  for (std::size_t c = 0; c < charts.charts.size(); ++c)
    if (charts.charts[c].mesh == m) charts.scale[c] = double(meshes[std::size_t(m)].texel_scale) * fit;
}

// Whether mesh m's charts fit one empty max_size page at `density` (the kd-tree packer: fast, and in
// practice no better than the horizon packer on a whole page of one mesh's charts; the final packing
// checks again).
bool mesh_fits_a_page(const ChartSet& charts, int m, double density, const AtlasOptions& options) {
  std::vector<std::size_t> mine;
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    if (charts.charts[c].mesh != m) continue;
    const double scale = density * charts.scale[c];
    if (charts.extent[c].x * scale + 1.0 > options.max_size || charts.extent[c].y * scale + 1.0 > options.max_size)
      return false;
    mine.push_back(c);
  }
  std::vector<Footprint> fps(mine.size());
  tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t i) {
    const std::size_t c = mine[i];
    fps[i] = rasterize(charts.charts[c], charts.angle[c], density * charts.scale[c]);
  });
  const std::vector<std::size_t> order = packing_order(fps);
  AtlasOptions kdtree = options;
  kdtree.packer = Packer::kdtree;
  return pack_in_order(std::move(fps), order, options.max_size, kdtree).fits;
}

// Per mesh, the fit factor (1, or the largest, to 8 halvings of a bracket, at which it fits one page).
std::vector<double> fit_meshes_to_pages(ChartSet& charts, std::span<const MeshInput> meshes, double density,
                                        const AtlasOptions& options, std::vector<std::string>& warnings) {
  std::vector<double> fit(meshes.size(), 1.0);
  for (int m = 0; m < int(meshes.size()); ++m) {
    if (mesh_fits_a_page(charts, m, density, options)) continue;
    double lo = 0.5, hi = 1.0;  // fit factors: lo fits, hi does not
    for (; lo > 1e-6; hi = lo, lo *= 0.5) {
      set_mesh_fit(charts, meshes, m, lo);
      if (mesh_fits_a_page(charts, m, density, options)) break;
    }
    for (int i = 0; i < 8; ++i) {
      const double mid = std::sqrt(lo * hi);
      set_mesh_fit(charts, meshes, m, mid);
      (mesh_fits_a_page(charts, m, density, options) ? lo : hi) = mid;
    }
    fit[std::size_t(m)] = lo;
    set_mesh_fit(charts, meshes, m, lo);
    char line[200];
    std::snprintf(line, sizeof line,
                  "mesh %d does not fit one %d² page at %.4g texels per metre: it gets %.4g (raise max_size to keep "
                  "the density)",
                  m, options.max_size, density * double(meshes[std::size_t(m)].texel_scale),
                  density * double(meshes[std::size_t(m)].texel_scale) * lo);
    warnings.push_back(line);
  }
  return fit;
}

// The smallest square page that takes every chart, grown by 5% a try; fits = false past max_size.
PagePacking pack_one_page(const std::vector<Footprint>& fps, const std::vector<std::size_t>& order,
                          const AtlasOptions& options) {
  double area = 0.0;
  int widest = 1, tallest = 1;
  for (const auto& fp : fps) {
    area += double(fp.width + options.padding) * double(fp.height + options.padding);
    widest = std::max(widest, fp.width);
    tallest = std::max(tallest, fp.height);
  }
  int side = std::max({round4(std::sqrt(area)), round4(widest), round4(tallest)});
  for (; side <= options.max_size; side = std::min(options.max_size, round4(side * 1.05))) {
    PagePacking p = pack_in_order(fps, order, side, options);
    if (!p.fits) {
      if (side == options.max_size) break;
      continue;
    }
    int used_w = 0, used_h = 0;
    for (std::size_t c = 0; c < fps.size(); ++c) {
      used_w = std::max(used_w, p.placement[c].x + fps[c].width);
      used_h = std::max(used_h, p.placement[c].y + fps[c].height);
    }
    p.width = std::max(4, round4(used_w));
    p.height = std::max(4, round4(used_h));
    return p;
  }
  return {};
}

// Several max_size pages: meshes largest first, each into the first page that takes all its charts.
// fits = false with failed_chart a chart of the mesh that not even an empty page holds.
PagePacking pack_several_pages(std::vector<Footprint> fps, const std::vector<std::size_t>& order,
                               const ChartSet& charts, std::size_t mesh_count, const AtlasOptions& options) {
  PagePacking r;
  r.width = r.height = options.max_size;
  std::vector<double> mesh_area(mesh_count, 0.0);
  std::vector<std::vector<std::size_t>> of_mesh(mesh_count);
  for (std::size_t c : order) {
    of_mesh[std::size_t(charts.charts[c].mesh)].push_back(c);
    mesh_area[std::size_t(charts.charts[c].mesh)] += double(fps[c].width) * fps[c].height;
  }
  std::vector<std::size_t> mesh_order(mesh_count);
  std::iota(mesh_order.begin(), mesh_order.end(), 0);
  std::stable_sort(mesh_order.begin(), mesh_order.end(),
                   [&](std::size_t a, std::size_t b) { return mesh_area[a] > mesh_area[b]; });
  std::vector<std::unique_ptr<PagePacker>> pages;
  r.placement.assign(fps.size(), Placement{});
  for (std::size_t m : mesh_order) {
    if (of_mesh[m].empty()) continue;
    for (std::size_t p = 0;; ++p) {
      const bool fresh = p == pages.size();
      if (fresh) pages.push_back(make_packer(options.packer, r.width, r.height));
      pages[p]->snapshot();
      const bool all = std::all_of(of_mesh[m].begin(), of_mesh[m].end(), [&](std::size_t c) {
        r.placement[c].page = int(p);
        return pages[p]->try_place(fps[c], options.padding, r.placement[c]);
      });
      if (all) break;
      pages[p]->restore();
      if (fresh) {
        r.failed_chart = of_mesh[m].front();
        return r;
      }
    }
  }
  r.pages = int(pages.size());
  r.fits = true;
  r.footprints = std::move(fps);
  return r;
}

}  // namespace

Result<DensityPacking> pack_at_texel_density(ChartSet& charts, std::span<const MeshInput> meshes,
                                             const AtlasOptions& options, std::vector<std::string>& warnings) {
  const double density = options.texel_density;
  DensityPacking out;
  out.mesh_fit = fit_meshes_to_pages(charts, meshes, density, options, warnings);
  for (int attempt = 0;; ++attempt) {
    if (!boxes_fit(charts, density, options.max_size, options.max_size)) {
      return Error{ErrorCode::bad_input, "a chart is larger than one " + std::to_string(options.max_size) +
                                             "² page at " + std::to_string(density) +
                                             " texels per metre; lower texel_density or raise max_size"};
    }
    std::vector<Footprint> fps = footprints_at(charts, density);
    const std::vector<std::size_t> order = packing_order(fps);
    out.packing = pack_one_page(fps, order, options);
    if (out.packing.fits) return out;
    out.packing = pack_several_pages(std::move(fps), order, charts, meshes.size(), options);
    if (out.packing.fits) return out;
    // The chosen packer did not fit what the kd-tree fitted: 5% less for that mesh, and again.
    if (attempt == 40) return Error{ErrorCode::internal, "atlas: could not fit a mesh on one page"};
    const int m = charts.charts[out.packing.failed_chart].mesh;
    out.mesh_fit[std::size_t(m)] *= 0.95;
    set_mesh_fit(charts, meshes, m, out.mesh_fit[std::size_t(m)]);
  }
}

}  // namespace kiln::atlas::detail
