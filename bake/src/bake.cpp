// The lightmapper's pipeline: stages 1–7 of kiln/bake/bake.h, timed, parallel over tiles of texels.
#include "kiln/bake/bake.h"

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>

#include <tbb/global_control.h>

#include "gather.h"
#include "integrator.h"
#include "light_stage.h"
#include "lightmap_cache.h"
#include "lights.h"
#include "post.h"
#include "raster.h"
#include "shadowmask.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake {

std::string_view to_string(Indirect indirect) { return indirect == Indirect::path ? "path" : "cache"; }

std::string_view to_string(Directional directional) {
  switch (directional) {
    case Directional::none: return "none";
    case Directional::sh: return "sh";
    case Directional::dominant: return "dominant";
  }
  return "none";
}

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

// The texel points do not depend on --seed: bakes with different seeds sample the same surface points, so
// their difference is the noise alone (which the tests and bench/bake measure that way).
constexpr std::uint32_t kPlacementSeed = 0x6b696c6eu;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Result<void> check_options(const BakeOptions& o) {
  auto bad = [](const std::string& what) { return Error{ErrorCode::usage, what}; };
  if (o.samples < 1 || o.samples > (1 << 20)) return bad("samples must be between 1 and 1048576");
  if (o.bounces != kAutoBounces && (o.bounces < 0 || o.bounces > 64))
    return bad("bounces must be between 0 and 64, or auto");
  if (o.min_samples < 1) return bad("min_samples must be at least 1");
  if (o.indirect == Indirect::cache && !(o.noise > 0.0f && o.noise < 1.0f)) return bad("noise must be in (0, 1)");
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
  if (o.directional != Directional::none && o.indirect != Indirect::cache)
    return bad("directional needs indirect cache (the path tracer keeps no directions)");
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

}  // namespace

namespace {

bool has_light(const scene::Scene& scene, const detail::LightSet& lights, const BakeOptions& options) {
  return !scene.lights.empty() || !options.punctual_lights.empty() || lights.has_emissive_triangles() ||
         !options.area_lights.empty() || options.environment ||
         glm::any(glm::greaterThan(options.sky, glm::vec3(0.0f)));
}

// Empty pages of the rasterized size, with each covered texel's chart.
std::vector<Page> empty_pages(const std::vector<PageTexels>& texels, const BakeOptions& options, BakeStats& stats) {
  std::vector<Page> pages(texels.size());
  for (std::size_t p = 0; p < texels.size(); ++p) {
    Page& page = pages[p];
    page.width = texels[p].width;
    page.height = texels[p].height;
    const std::size_t n = std::size_t(page.width) * page.height;
    page.irradiance.assign(n, glm::vec3(0.0f));
    page.direct.assign(n, glm::vec3(0.0f));
    page.indirect.assign(n, glm::vec3(0.0f));
    if (options.indirect == Indirect::cache) page.sky.assign(n, glm::vec3(0.0f));
    if (options.directional != Directional::none) page.direction.assign(n, glm::mat3(0.0f));
    if (options.ao_distance > 0.0f) page.ao.assign(n, 0.0f);
    page.state.assign(n, TexelState::empty);
    page.chart.assign(n, -1);
    page.position.assign(n, glm::vec3(0.0f));
    page.normal.assign(n, glm::vec3(0.0f));
    page.noise.assign(n, 0.0f);
    page.indirect_noise.assign(n, 0.0f);
    page.samples.assign(n, 0.0f);
    page.region.assign(n, -1);
    for (std::size_t k = 0; k < texels[p].texel.size(); ++k) page.chart[texels[p].texel[k]] = texels[p].chart[k];
    stats.texels += texels[p].texel.size();
    stats.sample_points += texels[p].points.size();
  }
  return pages;
}

// Stages 5–7, each handing the pages to options.on_stage when it has run.
Result<void> post_passes(const detail::SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                         std::span<const std::size_t> instance_of_mesh, const BakeOptions& options, float texel_size,
                         Lightmaps& out) {
  auto stage_pages = [&](std::string_view name) {
    if (options.on_stage) options.on_stage(name, out.pages);
  };
  stage_pages("4-light");
  if (!report(options.progress, "bake: post", 0.0)) return Error{ErrorCode::cancelled, "bake: cancelled"};
  if (options.denoise) {
    for (Page& page : out.pages) detail::denoise_indirect(page, texel_size, options.indirect == Indirect::cache);
    stage_pages("5-denoise");
  }
  for (const Page& page : out.pages)
    for (auto s : page.state) {
      out.stats.valid_texels += s == TexelState::valid;
      out.stats.invalid_texels += s == TexelState::invalid;
    }
  if (options.dilate) {
    detail::dilate(out.pages, atlas.padding, texel_size);
    stage_pages("6-dilate");
  }
  if (options.stitch_seams && options.seam_iterations > 0) {
    const auto seams = detail::find_seams(surfaces, atlas, instance_of_mesh, options.hard_angle_degrees);
    detail::stitch_seams(out.pages, seams, options.seam_iterations);
    stage_pages("7-seams");
  }
  report(options.progress, "bake: post", 1.0);
  return {};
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
  auto channels = detail::mixed_channels(scene, options, texels, out.warnings);
  if (!channels) return channels.error();
  const detail::LightSet lights(surfaces, options, std::move(*channels));
  out.mixed = detail::mixed_lights(lights);
  if (!has_light(scene, lights, options))
    out.warnings.push_back(
        "the scene has no light (no punctual, emissive, area light, sky or environment): the lightmaps are black");
  out.pages = empty_pages(texels, options, stats);

  // 3 validity, 4 light
  const float texel_size = atlas.texel_density > 0 ? float(1.0 / atlas.texel_density) : 0.0f;
  detail::LightStage stage(tracer, texels, out.pages, options, stats);
  const detail::LightmapCache cache(atlas, instance_of_mesh, surfaces.instance_count());
  const Result<void> lit =
      options.indirect == Indirect::path
          ? detail::light_by_paths(stage, detail::Integrator(surfaces, tracer, lights, options))
          : detail::light_by_cache(stage, detail::Gatherer(surfaces, tracer, lights, cache, options), texel_size);
  if (!lit) return lit.error();
  if (auto e = tracer.take_error(); !e.empty()) return Error{ErrorCode::internal, e};
  stats.closest_rays = stage.closest_rays.load();
  stats.shadow_rays = stage.shadow_rays.load();
  stats.rays = stats.closest_rays + stats.shadow_rays;
  for (const auto& valid : stage.point_valid)
    for (char v : valid) {
      stats.invalid_points += v == 0;
      stats.far_side_points += v == 2;
    }

  // 5–7 post
  t = Clock::now();
  if (auto r = post_passes(surfaces, atlas, instance_of_mesh, options, texel_size, out); !r) return r.error();
  stage_done("post", t);
  stats.seconds = seconds_since(start);
  return out;
}

}  // namespace kiln::bake
