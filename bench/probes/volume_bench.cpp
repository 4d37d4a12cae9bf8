// bench/probes: probe-volume irradiance against irradiance traced where it is asked for.
//
//   volume_bench SCENE --grid NX,NY,NZ [--points 200] [--density 10] [--seed 1]
//
// Bakes SCENE's lightmaps (10 texels/m, sky 0.6, 0.7, 1.0 and a sun travelling −0.3, −0.9, −0.3 of 10,
// as bench/bake's error_vs_time does), captures the grid's probes with their visibility, and at `points`
// random points in open space (a probe captured there is valid and not moved: not inside geometry)
// compares E for the six axis normals from
//   volume      kiln::probes::volume_irradiance (trilinear × side × visibility)
//   trilinear   the same without the visibility weight
//   nearest     the four nearest valid probes by inverse squared distance (kiln view's per-instance blend)
// against E from a probe captured at the point itself (its SH9). Prints JSON: median and p90 of the
// relative luminance error of each, over points × normals whose reference E is above 5% of the median.
#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "kiln/bake/probe_capture.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/volume.h"
#include "kiln/scene/load.h"

namespace {

using namespace kiln;

double lum(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

probes::SH9 sh_of(const bake::CapturedProbe& p) {
  return probes::project(probes::cube_to_equirect(p.radiance, 4 * p.radiance.size, 2 * p.radiance.size));
}


std::pair<double, double> median_p90(std::vector<double> e) {
  if (e.empty()) return {0.0, 0.0};
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[std::min(e.size() - 1, e.size() * 9 / 10)]};
}

int run(const std::string& file, glm::ivec3 counts, int n_points, float density, std::uint32_t seed) {
  auto loaded = scene::load_scene(file);
  if (!loaded) return std::fprintf(stderr, "volume_bench: %s\n", loaded.error().message.c_str()), 3;
  const scene::Scene& s = *loaded;
  bake::BakeOptions o;
  o.sky = glm::vec3(0.6f, 0.7f, 1.0f);
  scene::Light sun;
  sun.name = "sun";
  sun.type = scene::LightType::directional;
  sun.direction = glm::normalize(glm::vec3(-0.3f, -0.9f, -0.3f));
  sun.intensity = 10.0f;
  o.punctual_lights.push_back(sun);
  o.seed = seed;
  atlas::AtlasOptions ao;
  ao.texel_density = density;
  auto sa = bake::build_scene_atlas(s, ao);
  if (!sa) return std::fprintf(stderr, "volume_bench: %s\n", sa.error().message.c_str()), 3;
  auto maps = bake::bake_lightmaps(s, sa->atlas, sa->instance_of_mesh, o);
  if (!maps) return std::fprintf(stderr, "volume_bench: %s\n", maps.error().message.c_str()), 1;

  const scene::Bounds b = s.bounds();
  const glm::vec3 lo(b.min), size(b.size());
  probes::ProbeVolume v;
  v.counts = counts;
  v.spacing = size / glm::vec3(counts);
  v.origin = lo + 0.5f * v.spacing;
  bake::ProbeCaptureOptions capture;
  capture.cube_size = 16;
  capture.visibility_distance = 1.5f * glm::length(v.spacing);
  v.visibility_size = capture.visibility_size;
  v.max_distance = capture.visibility_distance;
  const auto grid = bake::probe_grid(s, counts);
  auto probes_or = bake::capture_probes(s, sa->atlas, sa->instance_of_mesh, *maps, o, grid, capture);
  if (!probes_or) return std::fprintf(stderr, "volume_bench: %s\n", probes_or.error().message.c_str()), 1;
  for (const auto& cp : *probes_or)
    v.probes.push_back({cp.position, cp.valid, cp.valid ? sh_of(cp) : probes::SH9{}, cp.moments});

  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 0.95f);
  std::vector<bake::ProbePoint> points;
  for (int i = 0; i < n_points; ++i) points.push_back({lo + glm::vec3(u(rng), u(rng), u(rng)) * size, "point", false});
  bake::ProbeCaptureOptions at_point;
  at_point.cube_size = 16;
  auto refs = bake::capture_probes(s, sa->atlas, sa->instance_of_mesh, *maps, o, points, at_point);
  if (!refs) return std::fprintf(stderr, "volume_bench: %s\n", refs.error().message.c_str()), 1;

  struct Sample {
    double ref, volume, trilinear, nearest;
  };
  std::vector<Sample> samples;
  int open = 0;
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& r : *refs) {
    if (!r.valid || r.moved) continue;
    ++open;
    const probes::SH9 sh = sh_of(r);
    for (const glm::vec3& n : axes)
      samples.push_back({lum(probes::irradiance(sh, glm::dvec3(n))), lum(probes::volume_irradiance(v, r.position, n)),
                         lum(probes::volume_irradiance(v, r.position, n, false)),
                         lum(probes::nearest_probes_irradiance(v, r.position, n))});
  }
  std::vector<double> refs_e;
  for (const Sample& x : samples) refs_e.push_back(x.ref);
  const double floor = 0.05 * median_p90(refs_e).first;
  std::vector<double> ev, et, en;
  for (const Sample& x : samples) {
    if (x.ref <= floor) continue;
    ev.push_back(std::fabs(x.volume - x.ref) / x.ref);
    et.push_back(std::fabs(x.trilinear - x.ref) / x.ref);
    en.push_back(std::fabs(x.nearest - x.ref) / x.ref);
  }
  const auto [mv, pv] = median_p90(ev);
  const auto [mt, pt] = median_p90(et);
  const auto [mn, pn] = median_p90(en);
  std::printf("{\"scene\": \"%s\", \"grid\": [%d, %d, %d], \"open_points\": %d, \"compared\": %zu,\n"
              " \"volume\": {\"median\": %.4f, \"p90\": %.4f}, \"trilinear\": {\"median\": %.4f, \"p90\": %.4f}, "
              "\"nearest\": {\"median\": %.4f, \"p90\": %.4f}}\n",
              file.c_str(), counts.x, counts.y, counts.z, open, ev.size(), mv, pv, mt, pt, mn, pn);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: volume_bench SCENE --grid NX,NY,NZ [--points 200] [--density 10] [--seed 1]\n");
    return 2;
  }
  glm::ivec3 counts(4, 4, 4);
  int points = 200;
  float density = 10.0f;
  std::uint32_t seed = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--grid" && std::sscanf(value.c_str(), "%d,%d,%d", &counts.x, &counts.y, &counts.z) == 3) continue;
    if (key == "--points") points = std::stoi(value);
    else if (key == "--density") density = std::stof(value);
    else if (key == "--seed") seed = std::uint32_t(std::stoul(value));
    else return std::fprintf(stderr, "volume_bench: unknown option %s\n", key.c_str()), 2;
  }
  return run(argv[1], counts, points, density, seed);
}
