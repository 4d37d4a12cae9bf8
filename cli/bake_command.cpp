// `kiln bake SCENE -o OUTDIR`: the settings from the command line and a bake config (the command line wins),
// then output::bake_directory() writes the atlas, lightmaps, probes and bake.json (docs/formats.md).
#include <algorithm>
#include <cstdio>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/output/bake_directory.h"

namespace kiln::cli {

int run_bake(const CommonArgs&, BakeArgs& args, ProgressReporter& progress) {
  output::BakeRequest request;
  request.scene = args.scene;
  request.output = args.output;
  request.settings = args.settings;
  request.config = args.config;
  request.progress = progress.callback();
  std::vector<std::string> in_config;
  auto given = [&](const std::string& key) { return args.given.count(key) > 0; };
  if (!args.config.empty())
    if (auto r = output::read_bake_config(args.config, request.settings, given, &in_config); !r) return fail(r.error());
  output::apply_quality(request.settings, [&](const std::string& key) {
    return given(key) || std::find(in_config.begin(), in_config.end(), key) != in_config.end();
  });
  auto baked = output::bake_directory(request);
  progress.finish();
  if (!baked) return fail(baked.error(), output::bake_settings(args.settings));
  char line[256];
  std::snprintf(line, sizeof line, "bake: %zu texels (%zu invalid) on %d page(s), %.3g Mrays at %.3g Mrays/s, %.2f s",
                baked->texels, baked->invalid_texels, baked->pages, double(baked->rays) * 1e-6,
                baked->rays_per_second * 1e-6, baked->seconds);
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
