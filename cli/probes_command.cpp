// `kiln probes --env FILE -o DIR`: the probe files of one distant environment — what Filament's cmgen
// does: SH9 (with the ringing figure, optionally deringed), an irradiance cube, the GGX pre-convolved
// specular levels and the split-sum DFG table (docs/formats.md "Probe files").
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/output/bake_directory.h"
#include "kiln/output/files.h"
#include "kiln/output/probe_files.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"

namespace kiln::cli {

using output::ProbeFileOptions;
using output::StagedDirectory;
using output::write_dfg;
using output::write_probe;
using output::write_text;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

namespace {

// `kiln probes SCENE --grid ...`: the probes need the scene's lightmaps, so bake it into a scratch folder
// and keep only the probe files, moved into DIR. A probe sees the lightmaps only through its cube texels,
// so a coarse bake does: 10 texels per metre, 64 samples, 2 bounces (`kiln bake --probes` bakes both at
// full quality).
int run_scene_probes(const ProbesArgs& args, ProgressReporter& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(args.output, ec);
  const fs::path scratch = fs::path(args.output) / (".kiln-bake-" + std::to_string(::getpid()));
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(dir, e);
    }
  } cleanup{scratch};
  output::BakeRequest bake;
  bake.scene = args.scene;
  bake.output = scratch;
  bake.settings.probes = args.grid.empty() ? "nodes" : args.grid;
  bake.settings.atlas.texel_density = 10.0f;
  bake.settings.samples = 64;
  bake.settings.bounces = "2";
  bake.settings.probe_size = std::min(args.size, 512);
  bake.settings.probe_samples = args.samples;
  bake.progress = progress.callback();
  auto baked = output::bake_directory(bake);
  progress.finish();
  if (!baked) {
    ProbesArgs names;  // the table's names and fields only
    return fail(baked.error(), probes_settings(names));
  }
  if (!fs::exists(scratch / "probes/probes.json"))
    return fail(bad_input(args.scene, "no probes: give --grid, or add nodes with extras.kiln.probe"));
  auto staged = StagedDirectory::open(args.output);
  if (!staged) return fail(staged.error());
  for (const auto& e : fs::directory_iterator(scratch / "probes", ec)) {
    fs::rename(e.path(), staged->staged(e.path().filename().string()), ec);
    if (ec)
      return fail({ErrorCode::io, (fs::path(args.output) / e.path().filename()).string() + ": cannot write the file"});
  }
  if (auto r = staged->commit("probes.json"); !r) return fail(r.error());
  return 0;
}

}  // namespace

int run_probes(const CommonArgs&, const ProbesArgs& args, ProgressReporter& progress) {
  if (!args.scene.empty()) return run_scene_probes(args, progress);
  const auto start = Clock::now();
  nlohmann::json stages = nlohmann::json::object();
  auto t = Clock::now();
  std::size_t bad = 0;
  auto loaded = probes::load_equirect(args.env, &bad);
  if (!loaded) return fail(loaded.error());
  if (bad > 0) log::warn(args.env + ": " + std::to_string(bad) + " non-finite or negative texels read as 0");
  const probes::EquirectMap& map = *loaded;
  stages["load"] = seconds_since(t);

  auto staged = StagedDirectory::open(args.output);
  if (!staged) return fail(staged.error());
  t = Clock::now();
  const probes::CubeMap cube = args.sh_only ? probes::CubeMap{} : probes::equirect_to_cube(map, args.size);
  ProbeFileOptions fo;
  fo.specular_samples = args.samples;
  fo.filtered = !args.no_filtering;
  fo.irradiance_method = args.irradiance_method;
  fo.irradiance_size = args.irradiance_size;
  fo.irradiance_samples = args.irradiance_samples;
  fo.sh_window = args.sh_window;
  fo.sh_only = args.sh_only;
  auto entry = write_probe(*staged, "", 0, map, cube, fo);
  if (!entry) return fail(entry.error());
  stages["probe"] = seconds_since(t);
  if (!progress.update("probes: probe", 1.0)) return fail({ErrorCode::cancelled, "probes: cancelled"});
  nlohmann::json probe = *entry;
  probe["position"] = {0.0, 0.0, 0.0};
  const double ringing = probe["sh_ringing"].get<double>();
  const double lambda = probe["sh_window_lambda"].get<double>();

  nlohmann::json manifest;
  manifest["source"] = {{"environment", args.env}, {"width", map.width}, {"height", map.height}};
  manifest["sh"] = {{"convention", "real SH, l <= 2, docs/formats.md order; coefficients of incident radiance"},
                    {"window", args.sh_window == "auto" ? "Sloan 2017 deringing, 1/(1 + lambda (l(l+1))^2)" : "none"}};
  if (!args.sh_only) {
    const int levels = int(probe["specular"].size());
    nlohmann::json roughness = nlohmann::json::array();
    for (int k = 0; k < levels; ++k) roughness.push_back(double(k) / double(levels - 1));
    manifest["specular"] = {
        {"levels", levels},        {"base_size", args.size},
        {"samples", args.samples}, {"filtered_importance_sampling", !args.no_filtering},
        {"roughness", roughness},  {"layout", "faces stacked top to bottom: +X, -X, +Y, -Y, +Z, -Z"}};
    manifest["irradiance"] = {{"method", args.irradiance_method},
                              {"size", args.irradiance_size},
                              {"samples", args.irradiance_method == "mc" ? args.irradiance_samples : 0}};
    t = Clock::now();
    if (auto r = write_dfg(*staged, "", args.dfg_size, manifest); !r) return fail(r.error());
    stages["dfg"] = seconds_since(t);
  }
  manifest["probes"] = nlohmann::json::array({probe});
  manifest["stats"] = {{"probes", 1},
                       {"invalid_probes", 0},
                       {"sh_ringing", ringing},
                       {"seconds", seconds_since(start)},
                       {"stages", stages}};
  if (auto r = write_text(staged->staged("probes.json"), manifest.dump(2) + "\n"); !r) return fail(r.error());
  if (auto r = staged->commit("probes.json"); !r) return fail(r.error());
  char line[200];
  std::snprintf(line, sizeof line, "probes: SH ringing %.4g (min irradiance luminance)%s, %.2f s", ringing,
                lambda > 0 ? ", deringed" : "", seconds_since(start));
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
