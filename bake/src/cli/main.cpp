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

  kiln::cli::AtlasArgs atlas_args;
  CLI::App* atlas = app.add_subcommand(
      "atlas", "Cut the lightmapped meshes into charts and pack them into lightmap pages: writes the scene "
               "as .glb with TEXCOORD_1 and the page of each primitive");
  atlas->add_option("scene", atlas_args.scene, "Scene file: .gltf, .glb or .obj")->required();
  atlas->add_option("-o,--output", atlas_args.output, "Output scene (.glb)")->required();
  auto* density = atlas->add_option("--texel-density", atlas_args.texel_density,
                                    "Texels per metre (times each node's extras.kiln.scale)")
                      ->capture_default_str()
                      ->check(CLI::PositiveNumber);
  atlas->add_option("--resolution", atlas_args.resolution,
                    "Fit everything on one N x N page at the largest texel density that fits")
      ->check(CLI::Range(16, 16384))
      ->excludes(density);
  atlas->add_option("--padding", atlas_args.padding, "Empty texels between any two charts")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  atlas->add_option("--packer", atlas_args.packer, "kdtree (rectangles, fast) or horizon (chart profiles)")
      ->capture_default_str()
      ->check(CLI::IsMember({"kdtree", "horizon"}));
  atlas->add_option("--max-size", atlas_args.max_size, "Largest page side in texels; more pages open beyond it")
      ->capture_default_str()
      ->check(CLI::Range(16, 16384));
  atlas->add_option("--hard-angle", atlas_args.hard_angle, "Dihedral angle (degrees) above which an edge cuts charts")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 180.0));
  atlas->add_option("--max-chart-area", atlas_args.max_chart_area, "Largest chart surface in m² (0: unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  atlas->add_option("--max-chart-size", atlas_args.max_chart_size, "Largest chart extent in metres (0: unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  atlas->add_option("--report", atlas_args.report, "Write the quality figures as JSON (atlas.json)");
  atlas->add_option("--debug-image", atlas_args.debug_image, "Write a PNG of the pages, each chart in its own colour");
  atlas->add_flag("-q,--quiet", common.quiet, "No progress or info lines (warnings and errors still print)");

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
    if (*atlas) return kiln::cli::run_atlas(common, atlas_args, progress);
  } catch (const std::exception& e) {
    return kiln::cli::fail({kiln::ErrorCode::internal, std::string("unexpected failure: ") + e.what()});
  }
  return 2;
}
