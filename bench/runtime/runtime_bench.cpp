// bench/runtime: the tiled lighting pass of `kiln view` against shading every light everywhere.
//
//   runtime_bench BAKEDIR --lights N [--size WxH] [--frames F] [--range R]
//
// Scatters N point lights (seeded, uniform in the scene's bounds, range R metres, default a tenth of the
// bounds' diagonal), renders F frames headless with per-tile culling and F without, and prints one JSON
// line: the median frame time of each (the first frame, which compiles the shaders, left out) and the
// largest difference between the two HDR frames relative to the brightest pixel (0 up to rounding when
// culling drops nothing).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "kiln/runtime/bake_data.h"
#include "kiln/runtime/view.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: runtime_bench BAKEDIR --lights N [--size WxH] [--frames F] [--range R]\n");
    return 2;
  }
  int lights = 64, frames = 9, w = 960, h = 540;
  float range = 0.0f;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--lights")
      lights = std::atoi(argv[i + 1]);
    else if (k == "--frames")
      frames = std::max(1, std::atoi(argv[i + 1]));
    else if (k == "--range")
      range = float(std::atof(argv[i + 1]));
    else if (k == "--size")
      std::sscanf(argv[i + 1], "%dx%d", &w, &h);
    else {
      std::fprintf(stderr, "runtime_bench: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  auto bake = kiln::runtime::load_bake(argv[1]);
  if (!bake) {
    std::fprintf(stderr, "runtime_bench: %s\n", bake.error().message.c_str());
    return 3;
  }
  const kiln::scene::Bounds b = bake->scene.bounds();
  const glm::vec3 lo(b.min), size(b.size());
  if (range <= 0.0f) range = 0.1f * glm::length(size);
  kiln::runtime::ViewOptions o;
  o.width = w;
  o.height = h;
  o.exposure = 1.0f;
  std::uint32_t state = 1u;
  auto rnd = [&state] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  for (int i = 0; i < lights; ++i) {
    kiln::runtime::PointLight l;
    l.position = lo + glm::vec3(rnd(), rnd(), rnd()) * size;
    l.intensity = glm::vec3(rnd(), rnd(), rnd()) * (0.05f * range * range);
    l.range = range;
    o.lights.push_back(l);
  }
  o.cull_lights = true;
  auto culled = kiln::runtime::time_frames(*bake, o, frames + 1);
  o.cull_lights = false;
  auto all = kiln::runtime::time_frames(*bake, o, frames + 1);
  if (!culled || !all) {
    std::fprintf(stderr, "runtime_bench: %s\n", (!culled ? culled.error() : all.error()).message.c_str());
    return 1;
  }
  // The first frame pays for shader compilation: leave it out.
  culled->erase(culled->begin());
  all->erase(all->begin());
  auto f_all = kiln::runtime::render_headless(*bake, o);
  o.cull_lights = true;
  auto f_culled = kiln::runtime::render_headless(*bake, o);
  if (!f_all || !f_culled) return 1;
  double brightest = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < f_all->hdr.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      brightest = std::max(brightest, double(f_all->hdr[i][c]));
      worst = std::max(worst, std::abs(double(f_all->hdr[i][c]) - double(f_culled->hdr[i][c])));
    }
  std::printf(
      "{\"lights\": %d, \"width\": %d, \"height\": %d, \"range\": %.4g, \"frames\": %d, "
      "\"culled_seconds\": %.6f, \"all_seconds\": %.6f, \"max_relative_difference\": %.3g, "
      "\"gl_errors\": %d, \"renderer\": \"%s\"}\n",
      lights, w, h, double(range), frames, median(*culled), median(*all), brightest > 0 ? worst / brightest : 0.0,
      f_all->gl_errors + f_culled->gl_errors, f_all->renderer.c_str());
  return 0;
}
