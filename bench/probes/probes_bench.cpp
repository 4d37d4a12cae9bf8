// bench/probes: error against time for the probe integrators, on every HDRI given.
//
//   probes_bench MAP.hdr ...   →  CSV on stdout: map,method,setting,seconds,relative_error
//
// Irradiance (against the brute-force sum over every map texel, at the 96 texel directions of a 4² cube):
//   sh-bands-1/2/3    SH of order 0, 1, 2 (1, 4, 9 coefficients), unwindowed
//   sh-windowed-3     order 2 with Sloan's deringing window (the least λ without negative irradiance)
//   mc-N              cosine-weighted Monte Carlo irradiance cube, N = 64 … 4096 samples per texel
// Specular (roughness 0.5, against the brute-force GGX convolution of the 32² source cube at 24 texel
// directions of the level): prefilter with N = 16 … 4096 samples, with and without filtered importance
// sampling. Errors are mean absolute errors relative to the mean reference, luminance.
// Also the ringing figure (minimum SH irradiance luminance) of each map, with and without the window, and
// (specular-level) every level of the default chain, on each map and on a sky with a small bright sun.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"
#include "kiln/probes/irradiance.h"
#include "kiln/probes/sh.h"
#include "kiln/probes/specular.h"

namespace {

using namespace kiln::probes;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double lum(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

SH9 truncate(const SH9& sh, int bands) {
  SH9 out = sh;
  for (int i = bands * bands; i < 9; ++i) out.c[i] = glm::dvec3(0.0);
  return out;
}

// A constant sky of 1 with a sun of radiance 5000 and 1.5° angular diameter, 40° above the horizon: the
// small bright source that a GGX lobe sampled alone misses.
EquirectMap sun_sky() {
  EquirectMap map = constant_equirect(2048, 1024, glm::vec3(1.0f));
  const glm::vec3 sun = glm::normalize(glm::vec3(0.6f, std::tan(0.698f), 0.3f));
  const float cos_radius = std::cos(0.75f * 3.14159265f / 180.0f);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x) {
      const float phi = (float(x) + 0.5f) / float(map.width) * 6.2831853f - 3.14159265f;
      const float theta = (float(y) + 0.5f) / float(map.height) * 3.14159265f;
      const glm::vec3 d(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
      if (glm::dot(d, sun) > cos_radius) map.radiance[std::size_t(y) * map.width + x] = glm::vec3(5000.0f);
    }
  return map;
}

// Every level of a 5-level chain at the default 1024 samples with filtered importance sampling, on a
// source cube of `size`: the mean absolute luminance error of each level's texels (every `stride`-th row
// and column) against the brute-force convolution, relative to the level's mean reference.
void specular_levels(const std::string& name, const EquirectMap& map, int size, int stride) {
  const CubeMap source = equirect_to_cube(map, size);
  SpecularOptions o;
  o.levels = 5;
  std::vector<CubeMap> chain;
  double secs = 1e30;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t = Clock::now();
    chain = prefilter_specular(source, o);
    secs = std::min(secs, seconds_since(t));
  }
  for (int k = 1; k < o.levels; ++k) {
    const double roughness = double(k) / (o.levels - 1);
    double e = 0, mean = 0;
    std::size_t n = 0;
    for (int f = 0; f < 6; ++f)
      for (int y = 0; y < chain[k].size; y += stride)
        for (int x = 0; x < chain[k].size; x += stride) {
          const glm::dvec3 d(texel_direction(chain[k], f, x, y));
          const double ref = lum(specular_brute_force(source, d, roughness));
          e += std::fabs(lum(glm::dvec3(chain[k].at(f, x, y))) - ref);
          mean += ref;
          ++n;
        }
    std::printf("%s,specular-level-%d,roughness-%.2f,%.6f,%.6g\n", name.c_str(), size, roughness, secs, e / mean);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: probes_bench MAP.hdr ...\n");
    return 2;
  }
  std::printf("map,method,setting,seconds,relative_error\n");
  const EquirectMap sun = sun_sky();
  specular_levels("sun-1.5deg-5000", sun, 32, 1);
  specular_levels("sun-1.5deg-5000", sun, 128, 4);
  for (int a = 1; a < argc; ++a) {
    auto loaded = load_equirect(argv[a]);
    if (!loaded) {
      std::fprintf(stderr, "probes_bench: %s\n", loaded.error().message.c_str());
      return 3;
    }
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    const EquirectMap& map = *loaded;
    const CubeMap dirs = make_cube(4);
    std::vector<glm::dvec3> normals, reference;
    double ref_mean = 0;
    for (int f = 0; f < 6; ++f)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
          normals.push_back(glm::dvec3(texel_direction(dirs, f, x, y)));
          reference.push_back(irradiance_brute_force(map, normals.back()));
          ref_mean += lum(reference.back()) / 96.0;
        }
    auto error_of = [&](auto&& eval) {
      double e = 0;
      for (std::size_t i = 0; i < normals.size(); ++i) e += std::fabs(lum(eval(i)) - lum(reference[i]));
      return e / double(normals.size()) / ref_mean;
    };
    auto t = Clock::now();
    const SH9 sh = project(map);
    const double t_project = seconds_since(t);
    for (int bands = 1; bands <= 3; ++bands) {
      const SH9 s = truncate(sh, bands);
      std::printf("%s,sh,bands-%d,%.6f,%.6g\n", name.c_str(), bands, t_project,
                  error_of([&](std::size_t i) { return irradiance(s, normals[i]); }));
    }
    t = Clock::now();
    const double lambda = deringing_lambda(sh);
    const SH9 windowed = window(sh, lambda);
    std::printf("%s,sh-windowed,bands-3,%.6f,%.6g\n", name.c_str(), t_project + seconds_since(t),
                error_of([&](std::size_t i) { return irradiance(windowed, normals[i]); }));
    std::printf("%s,ringing,unwindowed,0,%.6g\n", name.c_str(), min_irradiance_luminance(sh) / ref_mean);
    std::printf("%s,ringing,windowed,0,%.6g\n", name.c_str(), min_irradiance_luminance(windowed) / ref_mean);
    for (int n = 64; n <= 4096; n *= 4) {
      CubeMap mc;
      double secs = 1e30;
      for (int rep = 0; rep < 3; ++rep) {  // best of three: these run in milliseconds
        t = Clock::now();
        mc = irradiance_cube_mc(map, 4, n);
        secs = std::min(secs, seconds_since(t));
      }
      std::printf("%s,mc,samples-%d,%.6f,%.6g\n", name.c_str(), n, secs,
                  error_of([&](std::size_t i) { return glm::dvec3(mc.faces[i / 16][i % 16]); }));
    }
    // Specular at roughness 0.5: level 2 of 5 on a 32² source.
    const CubeMap source = equirect_to_cube(map, 32);
    const int levels = 5, k = 2;
    const double roughness = double(k) / (levels - 1);
    std::vector<glm::dvec3> spec_dirs, spec_ref;
    double spec_mean = 0;
    const CubeMap level_dirs = make_cube(32 >> k);
    for (int f = 0; f < 6; ++f)
      for (int y = 1; y < level_dirs.size; y += 3)
        for (int x = 1; x < level_dirs.size; x += 3) {
          spec_dirs.push_back(glm::dvec3(texel_direction(level_dirs, f, x, y)));
          spec_ref.push_back(specular_brute_force(source, spec_dirs.back(), roughness));
          spec_mean += lum(spec_ref.back());
        }
    spec_mean /= double(spec_dirs.size());
    for (bool filtered : {true, false})
      for (int n = 16; n <= 4096; n *= 4) {
        SpecularOptions o;
        o.levels = levels;
        o.samples = n;
        o.filtered = filtered;
        std::vector<CubeMap> chain;
        double secs = 1e30;
        for (int rep = 0; rep < 3; ++rep) {  // best of three
          t = Clock::now();
          chain = prefilter_specular(source, o);
          secs = std::min(secs, seconds_since(t));
        }
        double e = 0;
        for (std::size_t i = 0; i < spec_dirs.size(); ++i) {
          const glm::vec3 d(spec_dirs[i]);
          e += std::fabs(lum(glm::dvec3(sample_mips({chain[k]}, d, 0.0f))) - lum(spec_ref[i]));
        }
        std::printf("%s,%s,samples-%d,%.6f,%.6g\n", name.c_str(), filtered ? "specular-fis" : "specular-plain", n, secs,
                    e / double(spec_dirs.size()) / spec_mean);
      }
    specular_levels(name, map, 32, 1);
    specular_levels(name, map, 128, 4);
    std::fflush(stdout);
  }
  return 0;
}
