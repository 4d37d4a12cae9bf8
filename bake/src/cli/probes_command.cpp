// `kiln probes --env FILE -o DIR`: the probe files of one distant environment — what Filament's cmgen
// does: SH9 (with the ringing figure, optionally deringed), an irradiance cube, the GGX pre-convolved
// specular levels and the split-sum DFG table (DESIGN.md "Output files").
#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/dfg.h"
#include "kiln/probes/environment.h"
#include "kiln/probes/io.h"
#include "kiln/probes/irradiance.h"
#include "kiln/probes/sh.h"
#include "kiln/probes/specular.h"
#include "output.h"

namespace kiln::cli {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

int run_probes(const CommonArgs&, const ProbesArgs& args, ProgressReporter& progress) {
  const auto start = Clock::now();
  nlohmann::json stages = nlohmann::json::object();
  auto t = Clock::now();
  std::size_t bad = 0;
  auto loaded = probes::load_equirect(args.env, &bad);
  if (!loaded) return fail(loaded.error());
  if (bad > 0) log::warn(args.env + ": " + std::to_string(bad) + " non-finite or negative texels read as 0");
  const probes::EquirectMap& map = *loaded;
  stages["load"] = seconds_since(t);

  t = Clock::now();
  const probes::SH9 raw = probes::project(map);
  const double ringing = probes::min_irradiance_luminance(raw);
  double lambda = 0.0;
  if (args.sh_window == "auto") lambda = probes::deringing_lambda(raw);
  const probes::SH9 sh = probes::window(raw, lambda);
  stages["sh"] = seconds_since(t);
  if (!progress.update("probes: sh", 1.0)) return fail({ErrorCode::cancelled, "probes: cancelled"});

  auto staged = StagedDirectory::open(args.output);
  if (!staged) return fail(staged.error());
  nlohmann::json probe = {{"position", {0.0, 0.0, 0.0}}, {"valid", true}};
  probe["sh"] = nlohmann::json::array();
  for (const auto& c : sh.c) probe["sh"].push_back({c.x, c.y, c.z});
  probe["sh_ringing"] = ringing;  // min luminance of the unwindowed irradiance: < 0 means a source rang
  probe["sh_window_lambda"] = lambda;
  probe["sh_ringing_after_window"] = probes::min_irradiance_luminance(sh);

  nlohmann::json manifest;
  manifest["source"] = {{"environment", args.env}, {"width", map.width}, {"height", map.height}};
  manifest["sh"] = {{"convention", "real SH, l <= 2, DESIGN.md order; coefficients of incident radiance"},
                    {"window", args.sh_window == "auto" ? "Sloan 2017 deringing, 1/(1 + lambda (l(l+1))^2)" : "none"}};
  if (!args.sh_only) {
    t = Clock::now();
    const probes::CubeMap cube = probes::equirect_to_cube(map, args.size);
    stages["cube"] = seconds_since(t);
    t = Clock::now();
    probes::SpecularOptions so;
    so.samples = args.samples;
    so.filtered = !args.no_filtering;
    const auto levels = probes::prefilter_specular(cube, so);
    stages["specular"] = seconds_since(t);
    if (!progress.update("probes: specular", 1.0)) return fail({ErrorCode::cancelled, "probes: cancelled"});
    nlohmann::json files = nlohmann::json::array(), roughness = nlohmann::json::array();
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const std::string name = "specular-0-" + std::to_string(k) + ".exr";
      if (auto r = probes::write_cube_exr(levels[k], staged->staged(name)); !r) return fail(r.error());
      files.push_back(name);
      roughness.push_back(double(k) / double(levels.size() - 1));
    }
    probe["specular"] = files;
    manifest["specular"] = {{"levels", levels.size()}, {"base_size", args.size}, {"samples", args.samples},
                            {"filtered_importance_sampling", !args.no_filtering}, {"roughness", roughness},
                            {"layout", "faces stacked top to bottom: +X, -X, +Y, -Y, +Z, -Z"}};
    t = Clock::now();
    const probes::CubeMap irr = args.irradiance_method == "sh"
                                    ? probes::irradiance_cube_sh(sh, args.irradiance_size)
                                    : probes::irradiance_cube_mc(map, args.irradiance_size, args.irradiance_samples);
    stages["irradiance"] = seconds_since(t);
    if (auto r = probes::write_cube_exr(irr, staged->staged("irradiance-0.exr")); !r) return fail(r.error());
    probe["irradiance"] = "irradiance-0.exr";
    manifest["irradiance"] = {{"method", args.irradiance_method}, {"size", args.irradiance_size},
                              {"samples", args.irradiance_method == "mc" ? args.irradiance_samples : 0}};
    t = Clock::now();
    const probes::DfgLut dfg = probes::compute_dfg(args.dfg_size, args.dfg_size);
    stages["dfg"] = seconds_since(t);
    if (auto r = probes::write_dfg_exr(dfg, staged->staged("dfg.exr")); !r) return fail(r.error());
    manifest["dfg"] = {{"file", "dfg.exr"}, {"width", dfg.width}, {"height", dfg.height},
                       {"channels", "R = scale, G = bias: specular = prefiltered x (F0 R + G)"}};
  }
  manifest["probes"] = nlohmann::json::array({probe});
  manifest["stats"] = {{"probes", 1}, {"invalid_probes", 0}, {"sh_ringing", ringing},
                       {"seconds", seconds_since(start)}, {"stages", stages}};
  if (auto r = write_text(staged->staged("probes.json"), manifest.dump(2) + "\n"); !r) return fail(r.error());
  if (auto r = staged->commit("probes.json"); !r) return fail(r.error());
  char line[200];
  std::snprintf(line, sizeof line, "probes: SH ringing %.4g (min irradiance luminance)%s, %.2f s", ringing,
                lambda > 0 ? ", deringed" : "", seconds_since(start));
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
