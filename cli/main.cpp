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

// The atlas options, shared by `kiln atlas` and `kiln bake`.
void add_atlas_options(CLI::App* app, kiln::cli::AtlasArgs& args) {
  auto* density = app->add_option("--texel-density", args.texel_density,
                                    "Texels per metre (times each node's extras.kiln.scale)")
                      ->capture_default_str()
                      ->check(CLI::PositiveNumber);
  app->add_option("--resolution", args.resolution,
                    "Fit everything on one N x N page at the largest texel density that fits")
      ->check(CLI::Range(16, 16384))
      ->excludes(density);
  app->add_option("--padding", args.padding, "Empty texels between any two charts")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app->add_option("--packer", args.packer, "kdtree (rectangles, fast) or horizon (chart profiles)")
      ->capture_default_str()
      ->check(CLI::IsMember({"kdtree", "horizon"}));
  app->add_option("--max-size", args.max_size, "Largest page side in texels; more pages open beyond it")
      ->capture_default_str()
      ->check(CLI::Range(16, 16384));
  app->add_option("--pack-retries", args.pack_retries,
                  "With --resolution: repackings per order when refining the density (0: fastest, no refinement)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app->add_option("--hard-angle", args.hard_angle, "Dihedral angle (degrees) above which an edge cuts charts")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 180.0));
  app->add_option("--max-chart-area", args.max_chart_area, "Largest chart surface in m² (0: unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--max-chart-size", args.max_chart_size, "Largest chart extent in metres (0: unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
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
  add_atlas_options(atlas, atlas_args);
  atlas->add_option("--report", atlas_args.report, "Write the quality figures as JSON (atlas.json)");
  atlas->add_option("--debug-image", atlas_args.debug_image, "Write a PNG of the pages, each chart in its own colour");
  atlas->add_option("--threads", atlas_args.threads, "Worker threads (0: all cores; the atlas is the same with any)")
      ->capture_default_str()->check(CLI::Range(0, 4096));
  atlas->add_flag("-q,--quiet", common.quiet, "No progress or info lines (warnings and errors still print)");

  kiln::cli::BakeArgs bake_args;
  CLI::App* bake = app.add_subcommand(
      "bake", "Bake direct and indirect diffuse lightmaps: writes OUTDIR/scene.glb with TEXCOORD_1, "
              "lightmap-<page>.exr (E in RGB, direct/indirect/ao layers) and the bake.json manifest");
  bake->add_option("scene", bake_args.scene, "Scene file: .gltf, .glb or .obj")->required();
  bake->add_option("-o,--output", bake_args.output, "Output directory")->required();
  add_atlas_options(bake, bake_args.atlas);
  bake->add_option("--samples", bake_args.samples, "Hemisphere paths per texel")
      ->capture_default_str()->check(CLI::Range(1, 1 << 20));
  bake->add_option("--bounces", bake_args.bounces, "Diffuse inter-reflections after the direct light (0: direct only)")
      ->capture_default_str()->check(CLI::Range(0, 64));
  bake->add_option("--texel-samples", bake_args.texel_samples, "Surface points per texel (the paths are spread over them)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  bake->add_option("--env", bake_args.env, "Equirectangular environment map (.hdr or .exr), importance sampled");
  bake->add_option("--env-intensity", bake_args.env_intensity, "Multiplier of the environment map")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  bake->add_option("--env-rotation", bake_args.env_rotation, "Turn of the environment about +Y, in degrees")
      ->capture_default_str();
  bake->add_option("--sky", bake_args.sky, "Constant sky radiance R,G,B (without --env)")
      ->delimiter(',')->expected(3)->check(CLI::NonNegativeNumber);
  bake->add_option("--ao-distance", bake_args.ao_distance, "Bake the ao.Y layer: occlusion within this many metres")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  bake->add_option("--ao-falloff", bake_args.ao_falloff, "AO weight (d / distance)^k for hits within the distance (0: binary)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  bake->add_option("--sun", bake_args.sun, "Add a sun: the direction its light travels X,Y,Z and its illuminance E")
      ->delimiter(',')->expected(4);
  bake->add_option("--sun-angle", bake_args.sun_angle, "Angular diameter of directional lights in degrees (soft shadows; the sun is 0.53)")
      ->capture_default_str()->check(CLI::Range(0.0, 89.0));
  bake->add_option("--validity-rays", bake_args.validity_rays, "Rays per surface point for the inside-geometry test (0: off)")
      ->capture_default_str()->check(CLI::Range(0, 4096));
  bake->add_option("--backface-fraction", bake_args.backface_fraction, "A point is inside geometry when more of its hits are back faces")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  bake->add_flag("--denoise", bake_args.denoise, "Edge-aware filter of the indirect light (normal, position, chart)");
  bake->add_flag("--no-seams", bake_args.no_seams, "Do not stitch chart seams");
  bake->add_flag("--no-dilate", bake_args.no_dilate, "Do not dilate into invalid and padding texels");
  bake->add_flag("--preview", bake_args.preview, "Also write preview-<page>.png, a tone-mapped picture of each page");
  bake->add_option("--probes", bake_args.probes,
                   "Light probes beside the lightmaps (OUTDIR/probes/): NX,NY,NZ for a grid over the scene's bounds, "
                   "or 'nodes' for the nodes with extras.kiln.probe / reflection_probe alone (always included)");
  bake->add_option("--probe-size", bake_args.probe_size, "Face size of each captured probe cube")
      ->capture_default_str()->check(CLI::Range(4, 512));
  bake->add_option("--probe-samples", bake_args.probe_samples, "GGX samples per specular texel of the probes")
      ->capture_default_str()->check(CLI::Range(1, 1 << 16));
  bake->add_option("--depfile", bake_args.depfile,
                   "Write a depfile (Make syntax) naming the scene and every file it references, for build systems");
  bake->add_option("--seed", bake_args.seed, "Sampler seed: the same seed gives the same lightmaps")->capture_default_str();
  bake->add_option("--threads", bake_args.threads, "Worker threads (0: all cores)")
      ->capture_default_str()->check(CLI::Range(0, 1024));
  bake->add_option("--config", bake_args.config, "Bake config JSON: any option above by name, and area_lights");
  bake->add_flag("-q,--quiet", common.quiet, "No progress or info lines (warnings and errors still print)");

  kiln::cli::ProbesArgs probes_args;
  CLI::App* probes = app.add_subcommand(
      "probes", "Probe files of a distant environment map, as Filament's cmgen: SH9 irradiance (and its ringing), "
                "an irradiance cube, GGX pre-convolved specular levels and the split-sum DFG table");
  auto* env_opt = probes->add_option("--env", probes_args.env, "Equirectangular environment map (.hdr or .exr)");
  auto* scene_opt = probes->add_option("scene", probes_args.scene,
                                       "Or a scene: it is baked (kiln bake's defaults) and probes are captured in it");
  probes->add_option("--grid", probes_args.grid, "With a scene: NX,NY,NZ probes over its bounds, or a spacing in metres")
      ->needs(scene_opt);
  env_opt->excludes(scene_opt);
  probes->require_option(1, 0);
  probes->add_option("-o,--output", probes_args.output, "Output directory")->required();
  probes->add_option("--size", probes_args.size, "Face size of specular level 0 (each level halves it)")
      ->capture_default_str()->check(CLI::Range(8, 4096));
  probes->add_option("--samples", probes_args.samples, "GGX samples per specular texel")
      ->capture_default_str()->check(CLI::Range(1, 1 << 16));
  probes->add_flag("--no-filtering", probes_args.no_filtering,
                   "Plain importance sampling (no source mip by sample pdf): for comparisons");
  probes->add_option("--irradiance-method", probes_args.irradiance_method, "sh (SH9, robust under suns) or mc (cosine-weighted Monte Carlo: exact for soft skies, fireflies under suns)")
      ->capture_default_str()->check(CLI::IsMember({"mc", "sh"}));
  probes->add_option("--irradiance-size", probes_args.irradiance_size, "Face size of the irradiance cube")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  probes->add_option("--irradiance-samples", probes_args.irradiance_samples, "Samples per irradiance texel (mc)")
      ->capture_default_str()->check(CLI::Range(1, 1 << 20));
  probes->add_option("--sh-window", probes_args.sh_window, "none, or auto: the least windowing that removes negative irradiance")
      ->capture_default_str()->check(CLI::IsMember({"none", "auto"}));
  probes->add_option("--dfg-size", probes_args.dfg_size, "Side of the DFG table")
      ->capture_default_str()->check(CLI::Range(8, 1024));
  probes->add_flag("--sh-only", probes_args.sh_only, "Only probes.json with the SH coefficients");
  probes->add_flag("-q,--quiet", common.quiet, "No progress or info lines (warnings and errors still print)");

  kiln::cli::ViewArgs view_args;
  CLI::App* view = app.add_subcommand(
      "view", "Preview a bake with deferred shading (OpenGL 4.5): in a window, or headless to a PNG "
              "(EGL; Mesa's llvmpipe needs no GPU and no display)");
  view->add_option("bakedir", view_args.bake_dir, "Output directory of kiln bake")->required();
  view->add_flag("--headless", view_args.headless, "Render one frame without a window and write it with -o");
  view->add_option("--size", view_args.size, "Frame size WxH")->capture_default_str();
  view->add_option("--camera", view_args.camera,
                   "ex,ey,ez,tx,ty,tz,fov_deg: eye, target and vertical field of view (default: the scene's first "
                   "camera, else framing the bounds)")
      ->delimiter(',')->expected(7);
  view->add_option("-o,--output", view_args.output, "PNG to write (headless), or a screenshot of the last frame (windowed)");
  view->add_option("--mode", view_args.mode, "lit, lightmap, albedo, normals, charts, probes or invalid")
      ->capture_default_str()->check(CLI::IsMember({"lit", "lightmap", "albedo", "normals", "charts", "probes", "invalid"}));
  view->add_option("--light", view_args.lights, "A dynamic point light x,y,z,r,g,b,range (intensity in candela-like units); repeatable");
  view->add_option("--exposure", view_args.exposure, "A fixed exposure scale instead of key / log-average luminance")
      ->check(CLI::PositiveNumber);
  view->add_option("--key", view_args.key, "Key value: the grey the log-average luminance maps to")
      ->capture_default_str()->check(CLI::PositiveNumber);
  view->add_option("--white", view_args.white, "Reinhard white point (exposed luminance that maps to white)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  view->add_flag("--no-tonemap", view_args.no_tonemap, "Linear output: HDR x exposure, clamped, sRGB-encoded");
  view->add_flag("--no-specular", view_args.no_specular, "Diffuse only: albedo/pi x E");
  view->add_flag("--bloom", view_args.bloom, "Add bloom (threshold, blur at quarter resolution, add back)");
  view->add_option("--frames", view_args.frames, "Windowed: close after this many frames (0: when you quit)")
      ->check(CLI::Range(0, 1 << 30));
  view->add_option("--hdr-output", view_args.hdr_output, "Headless: also write the linear HDR frame as OpenEXR");
  view->add_flag("-q,--quiet", common.quiet, "No info lines (warnings and errors still print)");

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
    if (*probes) {
      if (probes_args.env.empty() && probes_args.scene.empty()) {
        std::cerr << "kiln: error: probes needs --env FILE or a SCENE (run 'kiln probes --help')" << std::endl;
        return 2;
      }
      return kiln::cli::run_probes(common, probes_args, progress);
    }
    if (*view) return kiln::cli::run_view(common, view_args);
    if (*bake) {
      for (const CLI::Option* opt : bake->get_options())
        if (opt->count() > 0)
          for (const auto& name : opt->get_lnames()) bake_args.given.insert(name);
      return kiln::cli::run_bake(common, bake_args, progress);
    }
  } catch (const std::exception& e) {
    return kiln::cli::fail({kiln::ErrorCode::internal, std::string("unexpected failure: ") + e.what()});
  }
  return 2;
}
