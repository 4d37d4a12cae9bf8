// `kiln atlas SCENE -o OUT.glb`: lightmap UVs for every lightmapped instance, the atlas report and a
// debug picture of the pages.
#include <chrono>
#include <optional>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "kiln/atlas/atlas.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/core/log.h"
#include "kiln/output/atlas_report.h"
#include "kiln/output/files.h"
#include "kiln/scene/load.h"
#include "kiln/scene/save.h"

namespace kiln::cli {

using output::write_png;
using output::write_text;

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

  auto built = bake::build_scene_atlas(s, output::atlas_options(args.atlas, progress.callback()));
  progress.finish();
  if (!built) {
    AtlasArgs names;  // the table's names and fields only
    return fail(built.error(), atlas_command_settings(names));
  }
  const atlas::Atlas& a = built->atlas;
  const auto& instance_of_mesh = built->instance_of_mesh;
  for (const auto& w : a.warnings) log::warn(s.path.string() + ": " + w);

  scene::SaveOptions save;
  save.atlas = bake::atlas_info(a);
  if (auto r = scene::save_glb(s, bake::atlas_updates(*built), args.output, save); !r) return fail(r.error());

  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.report.empty()) {
    if (auto r = write_text(args.report,
                            output::atlas_report(a, args.atlas.packer, s, instance_of_mesh, total).dump(2) + "\n");
        !r) {
      return fail(r.error());
    }
  }
  if (!args.debug_image.empty()) {
    int scale = a.width <= 256 ? 4 : a.width <= 512 ? 2 : 1;
    const auto img = atlas::render_debug_image(a, scale);
    if (auto r = write_png(args.debug_image, img.width, img.height, img.rgb); !r) return fail(r.error());
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "atlas: %zu charts on %d page(s) of %dx%d at %.4g texels/m, utilization %.1f%%, stretch L2 %.3f",
                a.stats.charts, a.pages, a.width, a.height, a.texel_density, 100.0 * a.stats.utilization,
                a.stats.stretch_l2);
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
