// bench/bake: the two measurements bench_bake.py charts.
//
//   bake_bench rays SCENE --rays N [--shadow-fraction F] [--threads T] [--robust 0|1]
//     A plain Embree loop over the same triangles as the bake: N incoherent rays from random surface
//     points (uniform by area) in cosine-weighted directions about the face normal, a fraction F of them
//     occlusion rays (default 0.5; bench_bake.py passes the bake's own mix from bake.json) and the rest
//     closest-hit, rtcIntersect1/rtcOccluded1 on every core with TBB. Prints JSON {rays, seconds,
//     rays_per_second}: what Embree alone traces on this machine, the bar for the bake's rays per second.
//     --robust 1 (the default) builds the scene as the bake does (RTC_SCENE_FLAG_ROBUST, high quality BVH);
//     0 gives Embree's defaults.
//
//   bake_bench convergence [--max-samples N] [--reference-samples N] [--cornell FILE] [--dump DIR]
//     RMS error against time for 16 … N samples per texel on scenes with analytic answers (furnace room,
//     sphere light over a plane) and on the Cornell box against a converged bake. Prints CSV. --dump DIR
//     writes the Cornell reference's texel points and E, and the scene's triangles, for mitsuba_reference.py.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <string>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include "../../tests/bake/bake_scenes.h"
#include "kiln/scene/load.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int usage() {
  std::fprintf(
      stderr,
      "usage: bake_bench rays SCENE --rays N [--shadow-fraction F] [--threads T] [--robust 0|1]\n"
      "       bake_bench convergence [--max-samples N] [--reference-samples N] [--cornell FILE] [--dump DIR]\n");
  return 2;
}

int run_rays(const std::string& file, long long n, double shadow_fraction, int threads, bool robust) {
  kiln::scene::LoadOptions load_options;
  load_options.decode_images = false;
  auto loaded = kiln::scene::load_scene(file, load_options);
  if (!loaded) {
    std::fprintf(stderr, "bake_bench: %s\n", loaded.error().message.c_str());
    return 3;
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  if (robust) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);  // what kiln's bake uses
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  struct Tri {
    glm::vec3 a, b, c, n;
  };
  std::vector<Tri> tris;
  std::vector<double> cdf;
  double area = 0;
  for (const auto& inst : loaded->instances) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, inst.positions.size()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, inst.triangle_count()));
    std::memcpy(v, inst.positions.data(), 12 * inst.positions.size());
    std::memcpy(idx, inst.indices.data(), 4 * inst.indices.size());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    for (std::size_t t = 0; t < inst.triangle_count(); ++t) {
      Tri tri{inst.positions[inst.indices[3 * t]],
              inst.positions[inst.indices[3 * t + 1]],
              inst.positions[inst.indices[3 * t + 2]],
              {}};
      const glm::vec3 c = glm::cross(tri.b - tri.a, tri.c - tri.a);
      const float len = glm::length(c);
      if (!(len > 0.0f)) continue;
      tri.n = c / len;
      tris.push_back(tri);
      area += 0.5 * len;
      cdf.push_back(area);
    }
  }
  rtcCommitScene(scene);
  // The ray origins and directions, drawn before timing.
  struct Ray {
    glm::vec3 o, d;
  };
  std::vector<Ray> rays(static_cast<std::size_t>(n));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const float extent = float(glm::length(loaded->bounds().size()));
  for (auto& r : rays) {
    const std::size_t t =
        std::min<std::size_t>(std::lower_bound(cdf.begin(), cdf.end(), u01(rng) * area) - cdf.begin(), tris.size() - 1);
    const Tri& tri = tris[t];
    double s = std::sqrt(u01(rng)), w = u01(rng);
    const glm::vec3 p = float(1 - s) * tri.a + float(s * (1 - w)) * tri.b + float(s * w) * tri.c;
    const double r1 = u01(rng), phi = 2 * kPi * u01(rng);
    const glm::vec3 helper = std::fabs(tri.n.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 tx = glm::normalize(glm::cross(helper, tri.n)), ty = glm::cross(tri.n, tx);
    r.d = glm::normalize(float(std::sqrt(r1) * std::cos(phi)) * tx + float(std::sqrt(r1) * std::sin(phi)) * ty +
                         float(std::sqrt(1 - r1)) * tri.n);
    r.o = p + tri.n * (1e-5f * extent);
  }
  const auto start = Clock::now();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 1024), [&](const auto& range) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const Ray& r = rays[i];
      // Occlusion rays spread evenly among the closest-hit ones, in the proportion asked for.
      if (std::floor(double(i + 1) * shadow_fraction) > std::floor(double(i) * shadow_fraction)) {
        RTCRay ray{r.o.x,       r.o.y, r.o.z, 0.0f, r.d.x, r.d.y, r.d.z, 0.0f, std::numeric_limits<float>::infinity(),
                   0xFFFFFFFFu, 0,     0};
        rtcOccluded1(scene, &ctx, &ray);
      } else {
        RTCRayHit rh{};
        rh.ray = {r.o.x,       r.o.y, r.o.z, 0.0f, r.d.x, r.d.y, r.d.z, 0.0f, std::numeric_limits<float>::infinity(),
                  0xFFFFFFFFu, 0,     0};
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
      }
    }
  });
  const double secs = seconds_since(start);
  std::printf(
      "{\"scene\": \"%s\", \"triangles\": %zu, \"robust\": %s, \"rays\": %lld, \"shadow_fraction\": %.4f, "
      "\"seconds\": %.6f, \"rays_per_second\": %.1f}\n",
      file.c_str(), tris.size(), robust ? "true" : "false", n, shadow_fraction, secs, double(n) / secs);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return 0;
}

using namespace kiln;
using bake::test::Baked;

struct Case {
  std::string name;
  scene::Scene scene;
  float texels_per_metre;
  bake::BakeOptions options;
  std::function<double(const bake::Page&, std::size_t)> expected;  // null: against a converged bake
};

// RMS over valid texels of (E − expected), relative to the mean expected value (green channel).
double relative_rms(const Baked& b, const std::function<double(const bake::Page&, std::size_t)>& expected) {
  double sum2 = 0, sum = 0;
  std::size_t n = 0;
  bake::test::for_valid_texels(b.maps, [&](const bake::Page& page, std::size_t i) {
    const double e = expected(page, i), d = page.irradiance[i].g - e;
    sum2 += d * d;
    sum += e;
    ++n;
  });
  return n && sum > 0 ? std::sqrt(sum2 / n) / (sum / n) : 0.0;
}

// The reference bake's texel points and E, and the scene's triangles and materials, for an independent
// renderer (bench/bake/mitsuba_reference.py): points.csv and scene.json in `dir`.
void dump_reference(const std::string& dir, const scene::Scene& s, const Baked& ref) {
  std::FILE* f = std::fopen((dir + "/points.csv").c_str(), "w");
  std::fprintf(f, "texel,x,y,z,nx,ny,nz,r,g,b\n");
  bake::test::for_valid_texels(ref.maps, [&](const bake::Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i], n = page.normal[i], e = page.irradiance[i];
    std::fprintf(f, "%zu,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g\n", i, p.x, p.y, p.z, n.x, n.y, n.z, e.r, e.g,
                 e.b);
  });
  std::fclose(f);
  f = std::fopen((dir + "/scene.json").c_str(), "w");
  std::fprintf(f, "{\"instances\": [\n");
  for (std::size_t k = 0; k < s.instances.size(); ++k) {
    const auto& inst = s.instances[k];
    const auto& m = s.materials[inst.material];
    const glm::vec3 a = m.albedo();
    std::fprintf(f, "%s{\"albedo\": [%g, %g, %g], \"emission\": [%g, %g, %g], \"double_sided\": %s, \"positions\": [",
                 k ? ",\n" : "", a.r, a.g, a.b, m.emissive.r, m.emissive.g, m.emissive.b,
                 m.double_sided ? "true" : "false");
    for (std::size_t v = 0; v < inst.positions.size(); ++v)
      std::fprintf(f, "%s%.8g, %.8g, %.8g", v ? ", " : "", inst.positions[v].x, inst.positions[v].y,
                   inst.positions[v].z);
    std::fprintf(f, "], \"indices\": [");
    for (std::size_t v = 0; v < inst.indices.size(); ++v) std::fprintf(f, "%s%u", v ? ", " : "", inst.indices[v]);
    std::fprintf(f, "]}");
  }
  std::fprintf(f, "\n]}\n");
  std::fclose(f);
}

int run_convergence(int max_samples, int reference_samples, const std::string& cornell, const std::string& dump) {
  std::vector<Case> cases;
  {  // furnace: E = π L (1 + ρ + ρ²) with B = 2
    Case c{"furnace (B=2)", {}, 6.0f, {}, nullptr};
    bake::test::add_material(c.scene, glm::vec3(0.5f), glm::vec3(1.0f));
    bake::test::add_box(c.scene, 0, {-1, -1, -1}, {1, 1, 1}, true, 2);
    c.options.bounces = 2;
    c.options.texel_samples = 1;  // E is uniform: no footprint averaging to separate from the noise
    c.expected = [](const bake::Page&, std::size_t) { return kPi * 1.75; };
    cases.push_back(std::move(c));
  }
  {  // sphere light over a plane: E = π L (R/D)² cosθ
    Case c{"sphere light", {}, 8.0f, {}, nullptr};
    bake::test::add_material(c.scene, glm::vec3(0.5f));
    bake::test::add_quad(c.scene, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);
    bake::AreaLight l;
    l.type = bake::AreaLightType::sphere;
    l.radius = 0.5f;
    l.position = {0.0f, 1.0f, 0.0f};
    l.radiance = glm::vec3(5.0f);
    c.options.area_lights = {l};
    c.options.bounces = 0;
    c.options.texel_samples = 1;  // the analytic E at the very point baked, not a texel's mean
    c.expected = [l](const bake::Page& page, std::size_t i) {
      const glm::dvec3 to = glm::dvec3(l.position) - glm::dvec3(page.position[i]);
      const double D = glm::length(to);
      return kPi * 5.0 * std::pow(l.radius / D, 2) * to.y / D;
    };
    cases.push_back(std::move(c));
  }
  if (!cornell.empty()) {
    auto loaded = scene::load_scene(cornell);
    if (!loaded) {
      std::fprintf(stderr, "bake_bench: %s\n", loaded.error().message.c_str());
      return 3;
    }
    Case c{"cornell box (B=3)", std::move(*loaded), 40.0f, {}, nullptr};
    c.options.bounces = 3;
    c.options.texel_samples = 1;  // one point per texel: an independent renderer can evaluate the same points
    cases.push_back(std::move(c));
  }
  std::printf("scene,samples,seconds,rays,relative_rms\n");
  for (auto& c : cases) {
    auto expected = c.expected;
    std::vector<glm::vec3> reference;
    if (!expected) {  // a converged bake with another seed
      bake::BakeOptions o = c.options;
      o.samples = reference_samples;
      o.seed = 12345;
      const Baked ref = bake::test::bake_scene(c.scene, c.texels_per_metre, o);
      if (!ref.error.empty()) return std::fprintf(stderr, "bake_bench: %s\n", ref.error.c_str()), 1;
      reference = ref.maps.pages[0].irradiance;
      if (!dump.empty()) dump_reference(dump, c.scene, ref);
      std::fprintf(stderr, "%s: reference of %d samples in %.1f s\n", c.name.c_str(), reference_samples,
                   ref.maps.stats.seconds);
      expected = [&reference](const bake::Page&, std::size_t i) { return double(reference[i].g); };
    }
    for (int spp = 16; spp <= max_samples; spp *= 2) {
      bake::BakeOptions o = c.options;
      o.samples = spp;
      const Baked b = bake::test::bake_scene(c.scene, c.texels_per_metre, o);
      if (!b.error.empty()) return std::fprintf(stderr, "bake_bench: %s\n", b.error.c_str()), 1;
      std::printf("%s,%d,%.6f,%llu,%.6g\n", c.name.c_str(), spp, b.maps.stats.seconds,
                  static_cast<unsigned long long>(b.maps.stats.rays), relative_rms(b, expected));
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string mode = argv[1];
  auto arg = [&](const char* name, const char* fallback) -> std::string {
    for (int i = 2; i + 1 < argc; ++i)
      if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
    return fallback;
  };
  if (mode == "rays" && argc >= 3)
    return run_rays(argv[2], std::stoll(arg("--rays", "4000000")), std::stod(arg("--shadow-fraction", "0.5")),
                    std::stoi(arg("--threads", "0")), arg("--robust", "1") == "1");
  if (mode == "convergence")
    return run_convergence(std::stoi(arg("--max-samples", "4096")), std::stoi(arg("--reference-samples", "16384")),
                           arg("--cornell", ""), arg("--dump", ""));
  return usage();
}
