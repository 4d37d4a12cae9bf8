// The lightmapper's pipeline: stages 1–7 of kiln/bake/bake.h, timed, parallel over tiles of texels.
#include "kiln/bake/bake.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "integrator.h"
#include "kiln/core/sampling.h"
#include "lights.h"
#include "post.h"
#include "raster.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake {

std::string_view to_string(AreaLightType type) {
  switch (type) {
    case AreaLightType::sphere: return "sphere";
    case AreaLightType::rectangle: return "rectangle";
    case AreaLightType::disk: return "disk";
    case AreaLightType::tube: return "tube";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
using detail::PageTexels;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Result<void> check_options(const BakeOptions& o) {
  auto bad = [](const std::string& what) { return Error{ErrorCode::usage, what}; };
  if (o.samples < 1 || o.samples > (1 << 20)) return bad("samples must be between 1 and 1048576");
  if (o.bounces < 0 || o.bounces > 64) return bad("bounces must be between 0 and 64");
  if (o.texel_samples < 1 || o.texel_samples > 64) return bad("texel_samples must be between 1 and 64");
  if (o.validity_rays < 0 || o.validity_rays > 4096) return bad("validity_rays must be between 0 and 4096");
  if (!(o.backface_fraction >= 0.0f && o.backface_fraction <= 1.0f))
    return bad("backface_fraction must be between 0 and 1");
  if (!(o.ao_distance >= 0.0f) || !std::isfinite(o.ao_distance)) return bad("ao_distance must be >= 0");
  if (!(o.ao_falloff >= 0.0f) || !std::isfinite(o.ao_falloff)) return bad("ao_falloff must be >= 0");
  if (!(o.sun_angle_degrees >= 0.0f && o.sun_angle_degrees < 90.0f)) return bad("sun_angle_degrees must be in [0, 90)");
  if (!(o.environment_intensity >= 0.0f) || !std::isfinite(o.environment_intensity))
    return bad("environment_intensity must be >= 0");
  if (!std::isfinite(o.environment_rotation_degrees)) return bad("environment_rotation_degrees must be finite");
  for (int c = 0; c < 3; ++c)
    if (!(o.sky[c] >= 0.0f) || !std::isfinite(o.sky[c])) return bad("sky must be finite and >= 0");
  if (o.seam_iterations < 0 || o.seam_iterations > 1000) return bad("seam_iterations must be between 0 and 1000");
  for (const auto& l : o.punctual_lights) {
    if (!(l.intensity >= 0.0f) || !std::isfinite(l.intensity))
      return bad("light '" + l.name + "': intensity must be >= 0");
    if (!(std::fabs(glm::length(l.direction) - 1.0f) < 1e-3f))
      return bad("light '" + l.name + "': direction must be a unit vector");
  }
  for (const auto& l : o.area_lights) {
    const std::string name = "area light '" + l.name + "': ";
    for (int c = 0; c < 3; ++c)
      if (!(l.radiance[c] >= 0.0f) || !std::isfinite(l.radiance[c]))
        return bad(name + "radiance must be finite and >= 0");
    const bool needs_radius = l.type != AreaLightType::rectangle;
    if (needs_radius && !(l.radius > 0.0f && std::isfinite(l.radius))) return bad(name + "radius must be > 0");
    if (l.type == AreaLightType::rectangle && !(glm::length(glm::cross(l.edge_u, l.edge_v)) > 0.0f))
      return bad(name + "edges must span an area");
    if (l.type == AreaLightType::disk && !(std::fabs(glm::length(l.normal) - 1.0f) < 1e-3f))
      return bad(name + "normal must be a unit vector");
  }
  return {};
}

// Runs body(page, k, rays, keep_going) over every covered texel of every page in tiles, in parallel;
// reports `stage` progress after each tile and whenever the body calls keep_going() (long texels), and
// stops early when the callback asks to. Returns false when cancelled.
template <class Body>
bool for_each_texel(const std::vector<PageTexels>& pages, const ProgressFn& progress, std::string_view stage,
                    std::atomic<std::uint64_t>& closest_rays, std::atomic<std::uint64_t>& shadow_rays, Body body) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> tiles;  // (page, first texel)
  constexpr std::uint32_t kTile = 64;
  std::size_t total = 0;
  for (std::uint32_t p = 0; p < pages.size(); ++p) {
    for (std::uint32_t k = 0; k < pages[p].texel.size(); k += kTile) tiles.push_back({p, k});
    total += pages[p].texel.size();
  }
  std::atomic<bool> stop{!report(progress, stage, 0.0)};
  std::atomic<std::size_t> done{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
    detail::set_flush_denormals();
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      if (stop.load(std::memory_order_relaxed)) return;
      const auto [p, first] = tiles[t];
      const std::uint32_t last = std::min<std::uint32_t>(first + kTile, std::uint32_t(pages[p].texel.size()));
      detail::RayCount local_rays;
      const std::function<bool()> keep_going = [&] {
        if (stop.load(std::memory_order_relaxed)) return false;
        if (!report(progress, stage, double(done.load()) / double(std::max<std::size_t>(total, 1)))) stop = true;
        return !stop.load();
      };
      for (std::uint32_t k = first; k < last && !stop.load(std::memory_order_relaxed); ++k)
        body(p, k, local_rays, keep_going);
      closest_rays.fetch_add(local_rays.closest, std::memory_order_relaxed);
      shadow_rays.fetch_add(local_rays.shadow, std::memory_order_relaxed);
      const std::size_t now = done.fetch_add(last - first) + (last - first);
      if (!report(progress, stage, double(now) / double(std::max<std::size_t>(total, 1)))) stop = true;
    }
  });
  return !stop.load();
}

// The texel points do not depend on --seed: bakes with different seeds sample the same surface points, so
// their difference is the noise alone (which the tests and bench/bake measure that way).
constexpr std::uint32_t kPlacementSeed = 0x6b696c6eu;

std::uint32_t point_stream(std::uint32_t page, std::uint32_t texel, std::uint32_t point) {
  return sampling::hash_combine(sampling::hash_combine(sampling::hash(page), texel), point);
}

}  // namespace

Result<Lightmaps> bake_lightmaps(const scene::Scene& scene, const atlas::Atlas& atlas,
                                 std::span<const std::size_t> instance_of_mesh, const BakeOptions& options) {
  if (auto ok = check_options(options); !ok) return ok.error();
  if (instance_of_mesh.size() != atlas.meshes.size())
    return Error{ErrorCode::internal, "bake: the atlas and the instance map disagree"};
  const auto start = Clock::now();
  std::optional<tbb::global_control> thread_limit;
  if (options.threads > 0) thread_limit.emplace(tbb::global_control::max_allowed_parallelism, options.threads);

  Lightmaps out;
  BakeStats& stats = out.stats;
  auto stage_done = [&](const char* name, Clock::time_point t) { stats.stages.push_back({name, seconds_since(t)}); };

  // 1 trace
  auto t = Clock::now();
  const detail::SceneSurfaces surfaces(scene);
  auto tracer_or = detail::Tracer::build(surfaces, options.threads);
  if (!tracer_or) return tracer_or.error();
  const detail::Tracer& tracer = **tracer_or;
  stage_done("trace_build", t);

  // 2 raster
  t = Clock::now();
  const std::vector<PageTexels> texels =
      detail::rasterize_pages(surfaces, atlas, instance_of_mesh, options.texel_samples, kPlacementSeed);
  stage_done("rasterize", t);

  const detail::LightSet lights(surfaces, options);
  const bool has_light = !scene.lights.empty() || !options.punctual_lights.empty() || lights.has_emissive_triangles() ||
                         !options.area_lights.empty() || options.environment ||
                         glm::any(glm::greaterThan(options.sky, glm::vec3(0.0f)));
  if (!has_light)
    out.warnings.push_back(
        "the scene has no light (no punctual, emissive, area light, sky or environment): the lightmaps are black");
  const detail::Integrator integrator(surfaces, tracer, lights, options);

  out.pages.resize(texels.size());
  for (std::size_t p = 0; p < texels.size(); ++p) {
    Page& page = out.pages[p];
    page.width = texels[p].width;
    page.height = texels[p].height;
    const std::size_t n = std::size_t(page.width) * page.height;
    page.irradiance.assign(n, glm::vec3(0.0f));
    page.direct.assign(n, glm::vec3(0.0f));
    page.indirect.assign(n, glm::vec3(0.0f));
    if (options.ao_distance > 0.0f) page.ao.assign(n, 0.0f);
    page.state.assign(n, TexelState::empty);
    page.chart.assign(n, -1);
    page.position.assign(n, glm::vec3(0.0f));
    page.normal.assign(n, glm::vec3(0.0f));
    for (std::size_t k = 0; k < texels[p].texel.size(); ++k) page.chart[texels[p].texel[k]] = texels[p].chart[k];
    stats.texels += texels[p].texel.size();
    stats.sample_points += texels[p].points.size();
  }

  // 3 validity
  std::atomic<std::uint64_t> closest_rays{0}, shadow_rays{0};
  std::vector<std::vector<char>> point_valid(texels.size());
  for (std::size_t p = 0; p < texels.size(); ++p) point_valid[p].assign(texels[p].points.size(), 1);
  t = Clock::now();
  bool go_on =
      for_each_texel(texels, options.progress, "bake: validity", closest_rays, shadow_rays,
                     [&](std::uint32_t p, std::uint32_t k, detail::RayCount& r, const std::function<bool()>&) {
                       const PageTexels& pt = texels[p];
                       auto& ok = point_valid[p];
                       const std::uint32_t b = pt.first[k], e = pt.first[k + 1];
                       for (std::uint32_t j = b; j < e; ++j)
                         ok[j] = integrator.valid(pt.points[j], point_stream(p, pt.texel[k], j - b) ^ 0x5bd1e995u, r);
                       // Keep the points on the side of the texel's first valid point (the most central).
                       std::uint32_t ref = b;
                       while (ref < e && !ok[ref]) ++ref;
                       float extent = 0.0f;
                       for (std::uint32_t j = b; j < e; ++j)
                         extent = std::max(extent, glm::length(pt.points[j].position - pt.points[b].position));
                       for (std::uint32_t j = ref + 1; j < e; ++j)
                         if (ok[j] && !integrator.same_side(pt.points[ref], pt.points[j], 0.5f * extent, r)) ok[j] = 2;
                     });
  stage_done("validity", t);
  double trace_seconds = stats.stages.back().second;
  if (!go_on) return Error{ErrorCode::cancelled, "bake: cancelled"};
  if (auto e = tracer.take_error(); !e.empty()) return Error{ErrorCode::internal, e};

  // 4 light
  const int points_per_texel = std::max(1, options.texel_samples);
  const int paths = std::max(1, options.samples / points_per_texel);
  t = Clock::now();
  go_on = for_each_texel(
      texels, options.progress, "bake: light", closest_rays, shadow_rays,
      [&](std::uint32_t p, std::uint32_t k, detail::RayCount& r, const std::function<bool()>& keep_going) {
        const PageTexels& pt = texels[p];
        Page& page = out.pages[p];
        detail::PointEstimate sum;
        glm::vec3 position(0.0f), normal(0.0f);
        int n = 0;
        for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j) {
          if (point_valid[p][j] != 1) continue;
          const auto e =
              integrator.estimate(pt.points[j], point_stream(p, pt.texel[k], j - pt.first[k]), paths, r, keep_going);
          sum.direct += e.direct;
          sum.indirect += e.indirect;
          sum.ao += e.ao;
          position += pt.points[j].position;
          normal += pt.points[j].shading_normal;
          ++n;
        }
        const std::uint32_t i = pt.texel[k];
        if (n == 0) {
          page.state[i] = TexelState::invalid;
          return;
        }
        page.state[i] = TexelState::valid;
        page.direct[i] = sum.direct / float(n);
        page.indirect[i] = sum.indirect / float(n);
        page.irradiance[i] = page.direct[i] + page.indirect[i];
        if (!page.ao.empty()) page.ao[i] = sum.ao / float(n);
        page.position[i] = position / float(n);
        page.normal[i] = glm::length(normal) > 0.0f ? glm::normalize(normal) : pt.points[pt.first[k]].shading_normal;
      });
  stage_done("light", t);
  trace_seconds += stats.stages.back().second;
  if (!go_on) return Error{ErrorCode::cancelled, "bake: cancelled"};
  if (auto e = tracer.take_error(); !e.empty()) return Error{ErrorCode::internal, e};
  stats.closest_rays = closest_rays.load();
  stats.shadow_rays = shadow_rays.load();
  stats.rays = stats.closest_rays + stats.shadow_rays;
  stats.trace_seconds = trace_seconds;
  for (std::size_t p = 0; p < texels.size(); ++p)
    for (char v : point_valid[p]) {
      stats.invalid_points += v == 0;
      stats.far_side_points += v == 2;
    }

  auto stage_pages = [&](std::string_view stage) {
    if (options.on_stage) options.on_stage(stage, out.pages);
  };
  stage_pages("4-light");

  // 5–7 post
  t = Clock::now();
  if (!report(options.progress, "bake: post", 0.0)) return Error{ErrorCode::cancelled, "bake: cancelled"};
  if (options.denoise) {
    const float texel_size = atlas.texel_density > 0 ? float(1.0 / atlas.texel_density) : 0.0f;
    for (std::size_t p = 0; p < texels.size(); ++p) detail::denoise_indirect(out.pages[p], texel_size);
    stage_pages("5-denoise");
  }
  for (auto& page : out.pages) {
    for (auto s : page.state) {
      stats.valid_texels += s == TexelState::valid;
      stats.invalid_texels += s == TexelState::invalid;
    }
  }
  if (options.dilate) {
    for (auto& page : out.pages) detail::dilate(page, atlas.padding);
    stage_pages("6-dilate");
  }
  if (options.stitch_seams && options.seam_iterations > 0) {
    const auto seams = detail::find_seams(surfaces, atlas, instance_of_mesh, options.hard_angle_degrees);
    detail::stitch_seams(out.pages, seams, options.seam_iterations);
    stage_pages("7-seams");
  }
  report(options.progress, "bake: post", 1.0);
  stage_done("post", t);
  stats.seconds = seconds_since(start);
  return out;
}

}  // namespace kiln::bake
