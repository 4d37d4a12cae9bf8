// The subcommands of the `kiln` command line. Each returns the process exit code (docs/cli.md).
#pragma once

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "kiln/output/bake_settings.h"
#include "kiln/output/settings.h"

#include "kiln/core/progress.h"
#include "kiln/core/result.h"
#include "kiln/scene/scene.h"

namespace kiln::cli {

struct CommonArgs {
  bool quiet = false;  // no progress, no info lines; warnings and errors still go to stderr
};

struct InfoArgs {
  std::string scene;
  bool json = false;  // machine-readable summary on stdout
};

int run_info(const CommonArgs& common, const InfoArgs& args, ProgressReporter& progress);

struct AtlasArgs {
  std::string scene;
  std::string output;       // .glb
  std::string report;       // atlas.json; empty: none
  std::string debug_image;  // atlas.png; empty: none
  int threads = 0;          // 0: all cores
  output::AtlasSettings atlas;
};

int run_atlas(const CommonArgs& common, const AtlasArgs& args, ProgressReporter& progress);

struct BakeArgs {
  std::string scene;
  std::string output;  // directory
  std::string config;  // bake config JSON: settings and area lights; the command line wins
  output::BakeSettings settings;
  std::set<std::string> given;  // the keys of the settings given on the command line
};

int run_bake(const CommonArgs& common, BakeArgs& args, ProgressReporter& progress);

struct ProbesArgs {
  std::string env;            // equirectangular .hdr/.exr
  std::string scene;          // or a scene: bake it, then capture probes on `grid`
  std::string grid;           // NX,NY,NZ or a spacing (as kiln bake --probes)
  std::string output;         // directory
  int size = 256;             // specular base size (cmgen's default)
  int samples = 1024;         // GGX samples per specular texel (cmgen's default)
  bool no_filtering = false;  // plain importance sampling instead of filtered
  int irradiance_size = 32;
  std::string irradiance_method = "sh";  // cmgen's choice: robust under suns (bench/probes)
  int irradiance_samples = 1024;
  std::string sh_window = "none";  // none | auto (Sloan's deringing)
  int dfg_size = 128;
  bool sh_only = false;
};

int run_probes(const CommonArgs& common, const ProbesArgs& args, ProgressReporter& progress);

struct ViewArgs {
  std::string bake_dir;
  bool headless = false;
  std::string size = "960x540";  // WxH
  std::vector<float> camera;     // ex,ey,ez,tx,ty,tz,fov_deg; empty: the scene's first camera or framing
  std::string output;            // PNG (headless: required; windowed: a screenshot of the last frame)
  std::string mode = "lit";
  std::vector<std::string> lights;  // "x,y,z,r,g,b,range" dynamic point lights
  float exposure = 0.0f;            // > 0: a fixed exposure scale instead of key / log-average
  float key = 0.18f;
  float white = 4.0f;
  bool no_tonemap = false;
  bool no_specular = false;
  bool bloom = false;
  int frames = 0;          // windowed: close after this many frames (0: when the user quits)
  std::string hdr_output;  // headless: also the linear HDR frame as EXR
};

int run_view(const CommonArgs& common, const ViewArgs& args);

// The options tables of the commands (the settings of `kiln bake` are output::bake_settings()). Positional
// arguments, -o, --config and --quiet are not in them: they say what to run, not how.
output::Settings info_settings(InfoArgs& args);
output::Settings atlas_command_settings(AtlasArgs& args);
output::Settings probes_settings(ProbesArgs& args);
output::Settings view_settings(ViewArgs& args);

// Prints "kiln: error: <message>" as one line on stderr and returns the exit code of `code`.
int fail(const Error& error);
// The same for an error of a library call configured from `settings`: field names become option names.
int fail(const Error& error, const output::Settings& settings);

}  // namespace kiln::cli
