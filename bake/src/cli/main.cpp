// kiln — the command line. Parses arguments with CLI11 (kept to this file: it is slow to compile) and
// dispatches to the subcommands in commands.h. Exit codes: 0 success, 1 internal error, 2 bad command
// line, 3 bad input file, 130 interrupted.
#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/core/result.h"

namespace {

kiln::ProgressReporter* g_progress = nullptr;

extern "C" void on_interrupt(int) {
  if (g_progress) g_progress->cancel();  // the running stage stops at its next progress report
}

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

namespace kiln::cli {

int fail(const Error& error) {
  std::cerr << "kiln: error: " << one_line(error.message) << std::endl;
  return exit_code(error.code);
}

}  // namespace kiln::cli

int main(int argc, char** argv) {
  CLI::App app{"kiln: offline baking pipeline for real-time renderers (lightmap atlases, lightmaps, probes).\n"
               "Run 'kiln <command> --help' for a command's options; docs/cli.md has the whole reference."};
  app.set_version_flag("--version", std::string("kiln ") + KILN_VERSION);
  app.require_subcommand(1, 1);
  app.set_help_all_flag("--help-all", "Print the help of every command");

  kiln::cli::CommonArgs common;
  kiln::cli::InfoArgs info_args;
  CLI::App* info = app.add_subcommand(
      "info", "Summarize a scene: instances, triangles, materials, lights, emitters, bounds, what would be "
              "lightmapped, and problems (degenerate triangles, non-manifold edges, missing images)");
  info->add_option("scene", info_args.scene, "Scene file: .gltf, .glb or .obj")->required();
  info->add_flag("--json", info_args.json, "Print the summary as JSON on stdout");
  info->add_flag("-q,--quiet", common.quiet, "No progress or info lines (warnings and errors still print)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::cerr << "kiln: error: " << one_line(e.what()) << " (run 'kiln --help')" << std::endl;
    return 2;
  }

  kiln::log::set_sink([&common](kiln::log::Level level, std::string_view message) {
    if (level >= kiln::log::Level::warning || (!common.quiet && level == kiln::log::Level::info)) {
      std::cerr << "kiln: " << (level >= kiln::log::Level::warning ? std::string(kiln::log::to_string(level)) + ": " : "")
                << message << '\n';
    }
  });
  kiln::ProgressReporter progress(std::cerr, kiln::ProgressReporter::style_for_stderr(common.quiet));
  g_progress = &progress;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);

  try {
    if (*info) return kiln::cli::run_info(common, info_args, progress);
  } catch (const std::exception& e) {
    return kiln::cli::fail({kiln::ErrorCode::internal, std::string("unexpected failure: ") + e.what()});
  }
  return 2;
}
