// The options tables of `kiln info`, `kiln atlas`, `kiln probes` and `kiln view` (commands.h); `kiln bake`'s
// is output::bake_settings().
#include <limits>

#include "commands.h"

namespace kiln::cli {

namespace {

using output::option;
using output::Settings;

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

Settings info_settings(InfoArgs& a) { return {option("json", "", &a.json, "Print the summary as JSON on stdout")}; }

Settings atlas_command_settings(AtlasArgs& a) {
  Settings t = output::atlas_settings(a.atlas);
  t.push_back(option("report", "", &a.report, "Write the quality figures as JSON (atlas.json)"));
  t.push_back(option("debug-image", "", &a.debug_image, "Write a PNG of the pages, each chart in its own colour"));
  t.push_back(
      option("threads", "", &a.threads, "Worker threads (0: all cores; the atlas is the same with any)").in(0, 4096));
  return t;
}

Settings probes_settings(ProbesArgs& a) {
  return {
      option("env", "", &a.env, "Equirectangular environment map (.hdr or .exr)"),
      option("grid", "", &a.grid, "With a scene: NX,NY,NZ probes over its bounds, or a spacing in metres"),
      option("size", "", &a.size, "Face size of specular level 0 (each level halves it)").in(8, 4096),
      option("samples", "", &a.samples, "GGX samples per specular texel").in(1, 1 << 16),
      option("no-filtering", "", &a.no_filtering,
             "Plain importance sampling (no source mip by sample pdf): for comparisons"),
      option("irradiance-method", "", &a.irradiance_method,
             "sh (SH9, robust under suns) or mc (cosine-weighted Monte Carlo: exact for soft skies, fireflies "
             "under suns)")
          .one_of({"sh", "mc"}),
      option("irradiance-size", "", &a.irradiance_size, "Face size of the irradiance cube").in(1, 1024),
      option("irradiance-samples", "", &a.irradiance_samples, "Samples per irradiance texel (mc)").in(1, 1 << 20),
      option("sh-window", "", &a.sh_window, "none, or auto: the least windowing that removes negative irradiance")
          .one_of({"none", "auto"}),
      option("dfg-size", "", &a.dfg_size, "Side of the DFG table").in(8, 1024),
      option("sh-only", "", &a.sh_only, "Only probes.json with the SH coefficients"),
  };
}

Settings view_settings(ViewArgs& a) {
  return {
      option("headless", "", &a.headless, "Render one frame without a window and write it with -o"),
      option("size", "", &a.size, "Frame size WxH"),
      option("camera", "", &a.camera,
             "ex,ey,ez,tx,ty,tz,fov_deg: eye, target and vertical field of view (default: the scene's first "
             "camera, else framing the bounds)")
          .numbers(7),
      option("mode", "", &a.mode, "What to show")
          .one_of({"lit", "lightmap", "albedo", "normals", "charts", "probes", "invalid"}),
      option("light", "", &a.lights,
             "A dynamic point light x,y,z,r,g,b,range (intensity in candela-like units); repeatable"),
      option("exposure", "", &a.exposure, "A fixed exposure scale instead of key / log-average luminance (0: auto)")
          .in(0, kInf),
      option("key", "", &a.key, "Key value: the grey the log-average luminance maps to").above_zero(),
      option("white", "", &a.white, "Reinhard white point (exposed luminance that maps to white)").above_zero(),
      option("no-tonemap", "", &a.no_tonemap, "Linear output: HDR x exposure, clamped, sRGB-encoded"),
      option("no-specular", "", &a.no_specular, "Diffuse only: albedo/pi x E"),
      option("bloom", "", &a.bloom, "Add bloom (threshold, blur at quarter resolution, add back)"),
      option("frames", "", &a.frames, "Windowed: close after this many frames (0: when you quit)").in(0, 1 << 30),
      option("hdr-output", "", &a.hdr_output, "Headless: also write the linear HDR frame as OpenEXR"),
  };
}

}  // namespace kiln::cli
