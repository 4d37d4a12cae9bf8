// The subcommands of the `kiln` command line. Each returns the process exit code (docs/cli.md).
#pragma once

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "kiln/atlas/atlas.h"

#include "kiln/core/progress.h"
#include "kiln/core/result.h"
#include "kiln/scene/scene.h"

namespace kiln::cli {

struct CommonArgs {
  bool quiet = false;  // no progress, no info lines; warnings and errors still go to stderr
};

struct InfoArgs {
  std::string scene;
  bool json = false;   // machine-readable summary on stdout
};

int run_info(const CommonArgs& common, const InfoArgs& args, ProgressReporter& progress);

struct AtlasArgs {
  std::string scene;
  std::string output;        // .glb
  std::string report;        // atlas.json; empty: none
  std::string debug_image;   // atlas.png; empty: none
  float texel_density = 40.0f;
  int resolution = 0;
  int padding = 2;
  int max_size = 4096;
  int pack_retries = 8;
  std::string packer = "kdtree";
  float hard_angle = 60.0f;
  float max_chart_area = 0.0f;
  float max_chart_size = 0.0f;
  int threads = 0;           // kiln atlas only (kiln bake has its own); 0: all cores
};

int run_atlas(const CommonArgs& common, const AtlasArgs& args, ProgressReporter& progress);
atlas::AtlasOptions atlas_options(const AtlasArgs& args, ProgressFn progress);
// The quality figures of DESIGN.md for atlas.json (and the atlas part of bake.json).
nlohmann::json atlas_report(const atlas::Atlas& a, const AtlasArgs& args, const scene::Scene& s,
                            const std::vector<std::size_t>& instance_of_mesh, double total_seconds);

struct BakeArgs {
  std::string scene;
  std::string output;          // directory
  AtlasArgs atlas;             // scene/output/report fields unused
  std::string config;          // bake config JSON: settings and area lights; the command line wins
  int samples = 256;
  int bounces = 2;
  int texel_samples = 4;
  std::uint32_t seed = 0;
  int threads = 0;
  std::string env;
  float env_intensity = 1.0f;
  float env_rotation = 0.0f;
  std::vector<float> sky;      // R,G,B radiance
  float ao_distance = 0.0f;
  float ao_falloff = 0.0f;
  float sun_angle = 0.0f;
  std::vector<float> sun;      // a directional light: travel direction x,y,z and illuminance E
  int validity_rays = 32;
  float backface_fraction = 0.5f;
  bool denoise = false;
  bool no_seams = false;
  bool no_dilate = false;
  bool preview = false;        // also write preview-<page>.png, tone-mapped
  std::string depfile;         // write a Makefile-syntax depfile: OUTDIR/bake.json and the files it depends on
  std::string probes;          // "NX,NY,NZ" (a grid over the bounds) or "nodes"; empty: the scene's probe nodes only
  int probe_size = 32;         // face size of each captured cube (specular level 0)
  int probe_samples = 256;     // GGX samples per specular texel of captured probes
  std::set<std::string> given; // the long names of the options given on the command line
};

int run_bake(const CommonArgs& common, BakeArgs& args, ProgressReporter& progress);

struct ProbesArgs {
  std::string env;                     // equirectangular .hdr/.exr
  std::string scene;                   // or a scene: bake it, then capture probes on `grid`
  std::string grid;                    // NX,NY,NZ or a spacing (as kiln bake --probes)
  std::string output;                  // directory
  int size = 256;                      // specular base size (cmgen's default)
  int samples = 1024;                  // GGX samples per specular texel (cmgen's default)
  bool no_filtering = false;           // plain importance sampling instead of filtered
  int irradiance_size = 32;
  std::string irradiance_method = "sh";        // cmgen's choice: robust under suns (bench/probes)
  int irradiance_samples = 1024;
  std::string sh_window = "none";      // none | auto (Sloan's deringing)
  int dfg_size = 128;
  bool sh_only = false;
};

int run_probes(const CommonArgs& common, const ProbesArgs& args, ProgressReporter& progress);

struct ViewArgs {
  std::string bake_dir;
  bool headless = false;
  std::string size = "960x540";        // WxH
  std::vector<float> camera;           // ex,ey,ez,tx,ty,tz,fov_deg; empty: the scene's first camera or framing
  std::string output;                  // PNG (headless: required; windowed: a screenshot of the last frame)
  std::string mode = "lit";
  std::vector<std::string> lights;     // "x,y,z,r,g,b,range" dynamic point lights
  float exposure = 0.0f;               // > 0: a fixed exposure scale instead of key / log-average
  float key = 0.18f;
  float white = 4.0f;
  bool no_tonemap = false;
  bool no_specular = false;
  bool bloom = false;
  int frames = 0;                      // windowed: close after this many frames (0: when the user quits)
  std::string hdr_output;              // headless: also the linear HDR frame as EXR
};

int run_view(const CommonArgs& common, const ViewArgs& args);

// Prints "kiln: error: <message>" as one line on stderr and returns the exit code of `code`.
int fail(const Error& error);

}  // namespace kiln::cli
