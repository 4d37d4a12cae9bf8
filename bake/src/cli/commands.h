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

// Prints "kiln: error: <message>" as one line on stderr and returns the exit code of `code`.
int fail(const Error& error);

}  // namespace kiln::cli
