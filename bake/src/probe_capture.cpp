// Light probes captured inside the baked scene (kiln/bake/probe_capture.h).
#include "kiln/bake/probe_capture.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/parallel_for.h>

#include "kiln/core/sampling.h"
#include "kiln/probes/volume.h"
#include "lights.h"
#include "post.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

glm::vec3 uniform_sphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = 2.0f * std::numbers::pi_v<float> * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// The distance moments of each octahedral texel seen from p (probe_capture.h): jittered rays per texel,
// misses and farther hits counting the visibility distance.
std::vector<glm::vec2> visibility_moments(const detail::Tracer& tracer, const glm::vec3& p, std::uint32_t seed,
                                          std::uint32_t stream, const ProbeCaptureOptions& capture) {
  const int size = capture.visibility_size, rays = std::max(1, capture.visibility_rays);
  const float far = capture.visibility_distance;
  std::vector<glm::vec2> moments(std::size_t(size) * size);
  tbb::parallel_for(0, size * size, [&](int texel) {
    const sampling::Sampler2D jitter(seed, stream ^ std::uint32_t(texel), 0x0C7Au);
    glm::dvec2 sum(0.0);
    for (int k = 0; k < rays; ++k) {
      const auto u = jitter(std::uint32_t(k));
      const glm::vec2 uv((float(texel % size) + u.x) / float(size), (float(texel / size) + u.y) / float(size));
      detail::Hit hit;
      const double d = tracer.intersect(p, probes::octahedral_decode(uv), far, hit) ? std::min(hit.t, far) : far;
      sum += glm::dvec2(d, d * d);
    }
    moments[std::size_t(texel)] = glm::vec2(sum / double(rays));
  });
  return moments;
}

}  // namespace

std::vector<ProbePoint> probe_grid(const scene::Scene& scene, glm::ivec3 n) {
  std::vector<ProbePoint> out;
  const scene::Bounds b = scene.bounds();
  if (b.empty() || n.x < 1 || n.y < 1 || n.z < 1) return out;
  const glm::dvec3 size = b.size();
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::dvec3 f((x + 0.5) / n.x, (y + 0.5) / n.y, (z + 0.5) / n.z);
        out.push_back({glm::vec3(b.min + f * size),
                       "grid " + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z), false});
      }
  return out;
}

std::vector<ProbePoint> probe_nodes(const scene::Scene& scene) {
  std::vector<ProbePoint> out;
  for (const auto& p : scene.probe_nodes) out.push_back({p.position, p.name, p.reflection});
  return out;
}

Result<std::vector<CapturedProbe>> capture_probes(const scene::Scene& scene, const atlas::Atlas& atlas,
                                                  std::span<const std::size_t> instance_of_mesh,
                                                  const Lightmaps& lightmaps, const BakeOptions& options,
                                                  std::span<const ProbePoint> points,
                                                  const ProbeCaptureOptions& capture) {
  if (capture.cube_size < 1 || capture.samples_per_texel < 1)
    return Error{ErrorCode::usage, "cube_size and samples_per_texel must be > 0"};
  if (capture.visibility_distance > 0.0f && (capture.visibility_size < 1 || capture.visibility_size > 64))
    return Error{ErrorCode::usage, "visibility_size must be between 1 and 64"};
  const detail::SceneSurfaces surfaces(scene);
  auto tracer_or = detail::Tracer::build(surfaces, options.threads);
  if (!tracer_or) return tracer_or.error();
  const detail::Tracer& tracer = **tracer_or;
  const detail::LightSet lights(surfaces, options);
  std::vector<int> mesh_of_instance(scene.instances.size(), -1);
  for (std::size_t m = 0; m < instance_of_mesh.size(); ++m) mesh_of_instance[instance_of_mesh[m]] = int(m);

  // Radiance leaving the surface hit along `dir`, towards the probe.
  auto radiance = [&](const glm::vec3& origin, const glm::vec3& dir, std::uint32_t stream, std::uint32_t index) {
    detail::Hit hit;
    if (!tracer.intersect(origin, dir, kInf, hit)) return lights.environment(dir);
    const glm::vec3 ng = surfaces.face_normal(hit.instance, hit.triangle);
    const bool front = glm::dot(dir, ng) < 0.0f;
    glm::vec3 l = surfaces.emission(hit.instance, hit.triangle, hit.b1, hit.b2, front);
    const glm::vec3 rho = surfaces.albedo(hit.instance, hit.triangle, hit.b1, hit.b2);
    const int m = mesh_of_instance[hit.instance];
    glm::vec3 e(0.0f);
    if (m >= 0) {
      const auto& mesh = atlas.meshes[m];
      const float b0 = 1.0f - hit.b1 - hit.b2;
      const glm::vec2 uv = b0 * mesh.uv[mesh.indices[3 * hit.triangle]] +
                           hit.b1 * mesh.uv[mesh.indices[3 * hit.triangle + 1]] +
                           hit.b2 * mesh.uv[mesh.indices[3 * hit.triangle + 2]];
      e = detail::sample_page(lightmaps.pages[mesh.page], uv);
    } else {  // not lightmapped: the direct light at the hit
      detail::SurfacePoint sp = surfaces.point(hit.instance, hit.triangle, hit.b1, hit.b2);
      if (!front) sp.geometric_normal = -sp.geometric_normal, sp.shading_normal = -sp.shading_normal;
      detail::RayCount rays;
      e = lights.estimate(tracer, sp, detail::VertexSamplers(options.seed, stream, 1), index, rays);
    }
    return l + rho * (1.0f / std::numbers::pi_v<float>)*e;
  };

  // Back faces seen from p: the fraction of hits, and the nearest back-face hit (to step out through).
  auto inside = [&](const glm::vec3& p, std::uint32_t stream, glm::vec3& exit) {
    const sampling::Sampler2D sampler(options.seed, stream, 0xBEEFu);
    int hits = 0, back = 0;
    float nearest = kInf;
    for (int i = 0; i < capture.validity_rays; ++i) {
      const auto u = sampler(std::uint32_t(i));
      const glm::vec3 d = uniform_sphere(u.x, u.y);
      detail::Hit hit;
      if (!tracer.intersect(p, d, kInf, hit)) continue;
      ++hits;
      const glm::vec3 ng = surfaces.face_normal(hit.instance, hit.triangle);
      if (glm::dot(d, ng) > 0.0f && !surfaces.material(hit.instance).double_sided) {
        ++back;
        if (hit.t < nearest) {
          nearest = hit.t;
          exit = p + d * hit.t + ng * std::max(0.01f, 0.02f * hit.t);  // just in front of that face
        }
      }
    }
    return hits > 0 && float(back) > capture.backface_fraction * float(hits);
  };

  std::vector<CapturedProbe> out(points.size());
  const int n = capture.cube_size;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!report(options.progress, "probes: capture", double(i) / double(std::max<std::size_t>(points.size(), 1))))
      return Error{ErrorCode::cancelled, "probes: cancelled"};
    CapturedProbe& probe = out[i];
    probe.point = points[i];
    probe.position = points[i].position;
    const std::uint32_t stream = sampling::hash_combine(0x70726f62u, std::uint32_t(i));
    glm::vec3 exit;
    if (inside(probe.position, stream, exit)) {
      glm::vec3 again;
      if (!inside(exit, stream ^ 1u, again)) {
        probe.position = exit;
        probe.moved = true;
      } else {
        probe.valid = false;
        continue;
      }
    }
    probe.radiance = probes::make_cube(n);
    tbb::parallel_for(0, 6 * n, [&](int row) {
      detail::set_flush_denormals();
      const int f = row / n, y = row % n;
      for (int x = 0; x < n; ++x) {
        const std::uint32_t texel = std::uint32_t(row * n + x);
        const sampling::Sampler2D jitter(options.seed, stream ^ texel, 0xCA7Eu);
        glm::vec3 sum(0.0f);
        for (int k = 0; k < capture.samples_per_texel; ++k) {
          const auto u = capture.samples_per_texel > 1 ? jitter(std::uint32_t(k)) : sampling::Point2{0.5f, 0.5f};
          const glm::vec3 d = probes::cube_direction(f, {(x + u.x) / n, (y + u.y) / n});
          sum += radiance(probe.position, d, stream ^ texel, std::uint32_t(k));
        }
        probe.radiance.at(f, x, y) = sum / float(capture.samples_per_texel);
      }
    });
    if (capture.visibility_distance > 0.0f && capture.visibility_size > 0)
      probe.moments = visibility_moments(tracer, probe.position, options.seed, stream ^ 0x7669u, capture);
  }
  report(options.progress, "probes: capture", 1.0);
  if (auto e = tracer.take_error(); !e.empty()) return Error{ErrorCode::internal, e};
  return out;
}

}  // namespace kiln::bake
