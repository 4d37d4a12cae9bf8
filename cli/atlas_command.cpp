// `kiln atlas SCENE -o OUT.glb`: lightmap UVs for every lightmapped instance, the atlas report and a
// debug picture of the pages.
#include <chrono>
#include <optional>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "commands.h"
#include "output.h"
#include "kiln/atlas/atlas.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/core/log.h"
#include "kiln/scene/load.h"
#include "kiln/scene/save.h"

namespace kiln::cli {

nlohmann::json atlas_report(const atlas::Atlas& a, const AtlasArgs& args, const scene::Scene& s,
                           const std::vector<std::size_t>& instance_of_mesh, double total_seconds) {
  const auto& st = a.stats;
  nlohmann::json j;
  j["scene"] = s.path.string();
  j["packer"] = args.packer;
  j["padding"] = a.padding;
  j["charts"] = st.charts;
  j["planar_charts"] = st.planar_charts;
  j["lscm_charts"] = st.lscm_charts;
  j["splits"] = st.splits;
  j["packs"] = st.packs;
  j["pages"] = a.pages;
  j["width"] = a.width;
  j["height"] = a.height;
  j["texel_density"] = a.texel_density;
  j["utilization"] = st.utilization;
  j["stretch"] = {{"l2", st.stretch_l2}, {"linf", st.stretch_linf}};
  j["overlaps"] = st.overlaps;
  j["padding_violations"] = st.padding_violations;
  j["flipped_triangles"] = st.flipped_triangles;
  j["warnings"] = a.warnings;
  j["seconds"] = {{"weld", st.seconds_weld},     {"segment", st.seconds_segment}, {"parameterize", st.seconds_unfold},
                  {"pack", st.seconds_pack},     {"atlas", st.seconds_atlas}, {"total", total_seconds}};
  std::vector<std::size_t> charts_per_mesh(a.meshes.size(), 0);
  for (const auto& c : a.charts) ++charts_per_mesh[c.mesh];
  j["instances"] = nlohmann::json::array();
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    j["instances"].push_back({{"name", s.instances[instance_of_mesh[m]].name},
                              {"charts", charts_per_mesh[m]},
                              {"page", a.meshes[m].page},
                              {"texel_density", a.meshes[m].texel_density}});
  }
  return j;
}

atlas::AtlasOptions atlas_options(const AtlasArgs& args, ProgressFn progress) {
  atlas::AtlasOptions options;
  options.texel_density = args.texel_density;
  options.resolution = args.resolution;
  options.padding = args.padding;
  options.max_size = args.max_size;
  options.pack_retries = args.pack_retries;
  options.packer = args.packer == "horizon" ? atlas::Packer::horizon : atlas::Packer::kdtree;
  options.hard_angle_degrees = args.hard_angle;
  options.max_chart_area = args.max_chart_area;
  options.max_chart_size = args.max_chart_size;
  options.progress = std::move(progress);
  return options;
}

int run_atlas(const CommonArgs&, const AtlasArgs& args, ProgressReporter& progress) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<tbb::global_control> thread_limit;
  if (args.threads > 0) thread_limit.emplace(tbb::global_control::max_allowed_parallelism, args.threads);
  // TBB starts its worker threads on first use: a task for them now starts them while the scene loads,
  // rather than in the atlas's first parallel loop (a millisecond on the living room).
  tbb::this_task_arena::enqueue([] {});
  scene::LoadOptions load_options;
  load_options.decode_images = false;  // the atlas needs geometry only
  load_options.progress = progress.callback();
  auto loaded = scene::load_scene(args.scene, load_options);
  if (!loaded) return fail(loaded.error());
  const scene::Scene& s = *loaded;
  for (const auto& w : s.warnings) log::warn(s.path.string() + ": " + w.message);

  auto built = bake::build_scene_atlas(s, atlas_options(args, progress.callback()));
  progress.finish();
  if (!built) return fail(built.error());
  const atlas::Atlas& a = built->atlas;
  const auto& instance_of_mesh = built->instance_of_mesh;
  for (const auto& w : a.warnings) log::warn(s.path.string() + ": " + w);

  scene::SaveOptions save;
  save.atlas = bake::atlas_info(a);
  if (auto r = scene::save_glb(s, bake::atlas_updates(*built), args.output, save); !r) return fail(r.error());

  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.report.empty()) {
    if (auto r = write_text(args.report, atlas_report(a, args, s, instance_of_mesh, total).dump(2) + "\n"); !r) {
      return fail(r.error());
    }
  }
  if (!args.debug_image.empty()) {
    int scale = a.width <= 256 ? 4 : a.width <= 512 ? 2 : 1;
    const auto img = atlas::render_debug_image(a, scale);
    if (auto r = write_png(args.debug_image, img.width, img.height, img.rgb); !r) return fail(r.error());
  }
  char line[256];
  std::snprintf(line, sizeof line, "atlas: %zu charts on %d page(s) of %dx%d at %.4g texels/m, utilization %.1f%%, stretch L2 %.3f",
                a.stats.charts, a.pages, a.width, a.height, a.texel_density, 100.0 * a.stats.utilization, a.stats.stretch_l2);
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
