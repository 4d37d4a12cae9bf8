// The subcommands of the `kiln` command line. Each returns the process exit code (docs/cli.md).
#pragma once

#include <string>

#include "kiln/core/progress.h"
#include "kiln/core/result.h"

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
  std::string packer = "kdtree";
  float hard_angle = 60.0f;
  float max_chart_area = 0.0f;
  float max_chart_size = 0.0f;
};

int run_atlas(const CommonArgs& common, const AtlasArgs& args, ProgressReporter& progress);

// Prints "kiln: error: <message>" as one line on stderr and returns the exit code of `code`.
int fail(const Error& error);

}  // namespace kiln::cli
