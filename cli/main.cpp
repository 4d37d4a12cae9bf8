// kiln — the command line. Parses arguments with CLI11 (kept to this file: it is slow to compile) and
// dispatches to the subcommands in commands.h. Exit codes: 0 success, 1 internal error, 2 bad command
// line, 3 bad input file, 130 interrupted.
#include <csignal>
#include <iostream>
#include <set>
#include <variant>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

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

// A CLI11 check that says what output::check_number() says, so the command line and bake configs word
// their range errors alike.
CLI::Validator range_of(const kiln::output::Setting& s) {
  return CLI::Validator(
      [s](std::string& text) -> std::string {
        double v = 0.0;
        try {
          std::size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "expected a number, got \"" + text + "\"";
        } catch (const std::exception&) {
          return "expected a number, got \"" + text + "\"";
        }
        return kiln::output::check_number(s, v).value_or("");
      },
      kiln::output::range_text(s));
}

// One CLI11 option per row of a table, writing into the table's target.
void add_settings(CLI::App* app, const kiln::output::Settings& settings) {
  for (const kiln::output::Setting& s : settings) {
    const std::string flag = "--" + s.name;
    CLI::Option* opt = std::visit(
        [&](auto* target) -> CLI::Option* {
          using T = std::remove_reference_t<decltype(*target)>;
          if constexpr (std::is_same_v<T, bool>) {
            return app->add_flag(flag, *target, s.help);
          } else {
            return app->add_option(flag, *target, s.help);
          }
        },
        s.target);
    const bool number = !std::holds_alternative<bool*>(s.target) && !std::holds_alternative<std::string*>(s.target) &&
                        !std::holds_alternative<std::vector<std::string>*>(s.target);
    if (std::holds_alternative<std::vector<float>*>(s.target)) opt->delimiter(',')->expected(s.count);
    if (!s.choices.empty()) opt->check(CLI::IsMember(s.choices));
    if (number) opt->check(range_of(s));
    if (!std::holds_alternative<bool*>(s.target) && !std::holds_alternative<std::vector<float>*>(s.target))
      opt->capture_default_str();
  }
}

// The keys of the table's options given on the command line (they win over a bake config).
std::set<std::string> given_keys(const CLI::App* app, const kiln::output::Settings& settings) {
  std::set<std::string> keys;
  for (const kiln::output::Setting& s : settings)
    if (app->get_option("--" + s.name)->count() > 0) keys.insert(s.key());
  return keys;
}

// `kiln --help-markdown`: the option table of every command, as docs/cli.md shows them.
void print_markdown() {
  kiln::cli::InfoArgs info;
  kiln::cli::AtlasArgs atlas;
  kiln::output::BakeSettings bake;
  kiln::cli::ProbesArgs probes;
  kiln::cli::ViewArgs view;
  std::cout << "### kiln info\n\n"
            << kiln::output::markdown(kiln::cli::info_settings(info)) << "\n"
            << "### kiln atlas\n\n"
            << kiln::output::markdown(kiln::cli::atlas_command_settings(atlas)) << "\n"
            << "### kiln bake\n\n"
            << kiln::output::markdown(kiln::output::bake_settings(bake)) << "\n"
            << "### kiln probes\n\n"
            << kiln::output::markdown(kiln::cli::probes_settings(probes)) << "\n"
            << "### kiln view\n\n"
            << kiln::output::markdown(kiln::cli::view_settings(view));
}

}  // namespace

namespace kiln::cli {

int fail(const Error& error) {
  std::cerr << "kiln: error: " << one_line(error.message) << std::endl;
  return exit_code(error.code);
}

int fail(const Error& error, const output::Settings& settings) {
  if (error.code != ErrorCode::usage) return fail(error);
  return fail({error.code, output::with_option_names(error.message, settings)});
}

}  // namespace kiln::cli

namespace {

// Everything the command line fills in.
struct Commands {
  kiln::cli::CommonArgs common;
  kiln::cli::InfoArgs info_args;
  kiln::cli::AtlasArgs atlas_args;
  kiln::cli::BakeArgs bake_args;
  kiln::cli::ProbesArgs probes_args;
  kiln::cli::ViewArgs view_args;
  CLI::App *info = nullptr, *atlas = nullptr, *bake = nullptr, *probes = nullptr, *view = nullptr;
};

constexpr const char* kScene = "Scene file: .gltf, .glb or .obj";
constexpr const char* kQuiet = "No progress or info lines (warnings and errors still print)";

void add_info(CLI::App& app, Commands& c) {
  c.info =
      app.add_subcommand("info",
                         "Summarize a scene: instances, triangles, materials, lights, emitters, bounds, what would be "
                         "lightmapped, and problems (degenerate triangles, non-manifold edges, missing images)");
  c.info->add_option("scene", c.info_args.scene, kScene)->required();
  add_settings(c.info, kiln::cli::info_settings(c.info_args));
  c.info->add_flag("-q,--quiet", c.common.quiet, kQuiet);
}

void add_atlas(CLI::App& app, Commands& c) {
  c.atlas =
      app.add_subcommand("atlas",
                         "Cut the lightmapped meshes into charts and pack them into lightmap pages: writes the scene "
                         "as .glb with TEXCOORD_1 and the page of each primitive");
  c.atlas->add_option("scene", c.atlas_args.scene, kScene)->required();
  c.atlas->add_option("-o,--output", c.atlas_args.output, "Output scene (.glb)")->required();
  add_settings(c.atlas, kiln::cli::atlas_command_settings(c.atlas_args));
  c.atlas->get_option("--resolution")->excludes("--texel-density");
  c.atlas->add_flag("-q,--quiet", c.common.quiet, kQuiet);
}

void add_bake(CLI::App& app, Commands& c) {
  c.bake = app.add_subcommand("bake",
                              "Bake direct and indirect diffuse lightmaps: writes OUTDIR/scene.glb with TEXCOORD_1, "
                              "lightmap-<page>.exr (E in RGB, direct/indirect/ao layers) and the bake.json manifest");
  c.bake->add_option("scene", c.bake_args.scene, kScene)->required();
  c.bake->add_option("-o,--output", c.bake_args.output, "Output directory")->required();
  add_settings(c.bake, kiln::output::bake_settings(c.bake_args.settings));
  c.bake->get_option("--resolution")->excludes("--texel-density");
  c.bake->add_option("--config", c.bake_args.config,
                     "Bake config JSON: any option above by name, and area_lights; the command line wins");
  c.bake->add_flag("-q,--quiet", c.common.quiet, kQuiet);
}

void add_probes(CLI::App& app, Commands& c) {
  c.probes = app.add_subcommand(
      "probes",
      "Probe files of a distant environment map, as Filament's cmgen: SH9 irradiance (and its ringing), "
      "an irradiance cube, GGX pre-convolved specular levels and the split-sum DFG table");
  auto* scene = c.probes->add_option("scene", c.probes_args.scene,
                                     "Or a scene: it is baked (kiln bake's defaults) and probes are captured in it");
  c.probes->add_option("-o,--output", c.probes_args.output, "Output directory")->required();
  add_settings(c.probes, kiln::cli::probes_settings(c.probes_args));
  c.probes->get_option("--grid")->needs(scene);
  c.probes->get_option("--env")->excludes(scene);
  c.probes->require_option(1, 0);
  c.probes->add_flag("-q,--quiet", c.common.quiet, kQuiet);
}

void add_view(CLI::App& app, Commands& c) {
  c.view = app.add_subcommand("view",
                              "Preview a bake with deferred shading (OpenGL 4.5): in a window, or headless to a PNG "
                              "(EGL; Mesa's llvmpipe needs no GPU and no display)");
  c.view->add_option("bakedir", c.view_args.bake_dir, "Output directory of kiln bake")->required();
  c.view->add_option("-o,--output", c.view_args.output,
                     "PNG to write (headless), or a screenshot of the last frame (windowed)");
  add_settings(c.view, kiln::cli::view_settings(c.view_args));
  c.view->add_flag("-q,--quiet", c.common.quiet, "No info lines (warnings and errors still print)");
}

int dispatch(Commands& c, kiln::ProgressReporter& progress) {
  using namespace kiln::cli;
  if (*c.info) return run_info(c.common, c.info_args, progress);
  if (*c.atlas) return run_atlas(c.common, c.atlas_args, progress);
  if (*c.probes) {
    if (c.probes_args.env.empty() && c.probes_args.scene.empty()) {
      std::cerr << "kiln: error: probes needs --env FILE or a SCENE (run 'kiln probes --help')" << std::endl;
      return 2;
    }
    return run_probes(c.common, c.probes_args, progress);
  }
  if (*c.view) return run_view(c.common, c.view_args);
  if (*c.bake) {
    c.bake_args.given = given_keys(c.bake, kiln::output::bake_settings(c.bake_args.settings));
    return run_bake(c.common, c.bake_args, progress);
  }
  return 2;
}

// Info and warnings on stderr, after the progress line they interrupt. Library warnings name option fields
// ("raise max_size"): the command line names its options instead.
void log_to_stderr(const kiln::cli::CommonArgs& common, kiln::ProgressReporter& progress) {
  kiln::log::set_sink([&common, &progress](kiln::log::Level level, std::string_view message) {
    static kiln::output::AtlasSettings defaults;
    static const kiln::output::Settings names = kiln::output::atlas_settings(defaults);
    if (level < kiln::log::Level::warning && (common.quiet || level != kiln::log::Level::info)) return;
    progress.finish();
    if (level >= kiln::log::Level::warning) {
      std::cerr << "kiln: " << kiln::log::to_string(level) << ": "
                << kiln::output::with_option_names(std::string(message), names) << '\n';
    } else {
      std::cerr << "kiln: " << message << '\n';
    }
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "kiln: offline baking pipeline for real-time renderers (lightmap atlases, lightmaps, probes).\n"
      "Run 'kiln <command> --help' for a command's options; docs/cli.md has the whole reference."};
  app.set_version_flag("--version", std::string("kiln ") + KILN_VERSION);
  app.set_help_all_flag("--help-all", "Print the help of every command");
  bool markdown = false;
  app.add_flag("--help-markdown", markdown, "Print the option tables of every command as Markdown (docs/cli.md)");
  Commands c;
  add_info(app, c);
  add_atlas(app, c);
  add_bake(app, c);
  add_probes(app, c);
  add_view(app, c);
  app.require_subcommand(0, 1);
  try {
    app.parse(argc, argv);
    if (markdown) {
      print_markdown();
      return 0;
    }
    if (app.get_subcommands().empty()) throw CLI::RequiredError("A subcommand");
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::cerr << "kiln: error: " << one_line(e.what()) << " (run 'kiln --help')" << std::endl;
    return 2;
  }

  kiln::ProgressReporter progress(std::cerr, kiln::ProgressReporter::style_for_stderr(c.common.quiet));
  log_to_stderr(c.common, progress);
  g_progress = &progress;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  // TBB's worker threads outlive main unless joined: a process that exits while they wind down races
  // whatever runs at exit (LeakSanitizer's check crashed on it), so the command joins them first.
  tbb::task_scheduler_handle workers{tbb::attach{}};
  int code = 0;
  try {
    code = dispatch(c, progress);
  } catch (const std::exception& e) {
    code = kiln::cli::fail({kiln::ErrorCode::internal, std::string("unexpected failure: ") + e.what()});
  }
  tbb::finalize(workers, std::nothrow);
  return code;
}
