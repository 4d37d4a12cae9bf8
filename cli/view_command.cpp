// `kiln view BAKEDIR`: the deferred preview of a bake (kiln::runtime), headless to a PNG or in a window.
#include <cstdio>
#include <sstream>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/output/files.h"
#include "kiln/runtime/view.h"

namespace kiln::cli {

using output::write_exr;
using output::write_png;

namespace fs = std::filesystem;

namespace {

Result<runtime::PointLight> parse_light(const std::string& text) {
  std::vector<float> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stof(item, &used));
      if (used != item.size()) v.clear();
    } catch (const std::exception&) {
      v.clear();
    }
    if (v.empty()) break;
  }
  if (v.size() != 7 || !(v[6] > 0.0f))
    return Error{ErrorCode::usage, "--light " + text + ": expected x,y,z,r,g,b,range with range > 0"};
  runtime::PointLight l;
  l.position = {v[0], v[1], v[2]};
  l.intensity = {v[3], v[4], v[5]};
  l.range = v[6];
  return l;
}

Result<void> write_frame_png(const runtime::Frame& f, const fs::path& path) {
  std::vector<std::uint8_t> rgb(std::size_t(f.width) * f.height * 3);
  for (std::size_t i = 0; i < std::size_t(f.width) * f.height; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = f.srgb[4 * i + std::size_t(c)];
  return write_png(path, f.width, f.height, rgb);
}

Result<void> write_frame_exr(const runtime::Frame& f, const fs::path& path) {
  std::vector<float> rgb(std::size_t(f.width) * f.height * 3);
  for (std::size_t i = 0; i < f.hdr.size(); ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = f.hdr[i][c];
  return write_exr(path, f.width, f.height, rgb);
}

}  // namespace

int run_view(const CommonArgs& common, const ViewArgs& args) {
  runtime::ViewOptions o;
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(args.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1 || w > 16384 || h > 16384)
    return fail({ErrorCode::usage, "--size " + args.size + ": expected WxH, e.g. 960x540"});
  o.width = w;
  o.height = h;
  o.mode = *runtime::parse_mode(args.mode);  // CLI11 checked the name
  if (!args.camera.empty()) {
    const auto& c = args.camera;
    runtime::ViewCamera cam{{c[0], c[1], c[2]}, {c[3], c[4], c[5]}, c[6]};
    if (!(c[6] > 0.0f && c[6] < 180.0f) || glm::length(cam.target - cam.eye) <= 0.0f)
      return fail(
          {ErrorCode::usage, "--camera: the eye must differ from the target and the field of view lie in (0, 180)"});
    o.camera = cam;
  }
  for (const auto& text : args.lights) {
    auto l = parse_light(text);
    if (!l) return fail(l.error());
    o.lights.push_back(*l);
  }
  if (args.exposure > 0.0f) o.exposure = args.exposure;
  o.key = args.key;
  o.white = args.white;
  o.tonemap = !args.no_tonemap;
  o.specular = !args.no_specular;
  o.bloom = args.bloom;
  if (args.headless && args.output.empty()) return fail({ErrorCode::usage, "view --headless needs -o shot.png"});

  auto bake = runtime::load_bake(args.bake_dir);
  if (!bake) return fail(bake.error());

  auto frame = args.headless ? runtime::render_headless(*bake, o) : runtime::run_window(*bake, o, args.frames);
  if (!frame) return fail(frame.error());
  if (frame->gl_errors > 0) log::warn("view: " + std::to_string(frame->gl_errors) + " OpenGL error(s) while rendering");
  if (!args.output.empty()) {
    if (auto r = write_frame_png(*frame, args.output); !r) return fail(r.error());
  }
  if (!args.hdr_output.empty()) {
    if (auto r = write_frame_exr(*frame, args.hdr_output); !r) return fail(r.error());
  }
  if (!common.quiet) {
    char line[256];
    std::snprintf(line, sizeof line, "view: %s %dx%d on %s, log-average luminance %.4g%s%s", args.mode.c_str(),
                  frame->width, frame->height, frame->renderer.c_str(), double(frame->log_average_luminance),
                  args.output.empty() ? "" : ", wrote ", args.output.c_str());
    log::info(line);
  }
  return 0;
}

}  // namespace kiln::cli
