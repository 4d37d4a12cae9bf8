// kiln/bake/bake.h — the lightmapper: direct and indirect diffuse irradiance into atlas pages, with Embree.
//
// Stages, in the order bake_lightmaps() runs them (the file that holds each in bake/src):
//   1 trace     tracer.cpp: an Embree 3 scene of every instance in world space; alpha-MASK materials are
//               alpha-tested
//   2 raster    raster.cpp: every page: the texels a chart covers, each with `texel_samples` surface points
//               inside the texel's footprint (points outside the surface are moved onto it)
//   3 validity  points whose hemisphere sees mostly back faces lie inside geometry and are dropped, and
//               so are points that geometry separates from the texel's central point (a texel that spans
//               a thin wall bakes one side only); a texel with no valid point is invalid and never lends
//               its value to a valid texel. Valid texels are joined into regions (Page::region) that
//               stop at texels touching geometry. cache: from the direct pass's first rays
//               (cache_stage.cpp); path: its own rays (path_stage.cpp)
//   4 light     lights.cpp: next-event estimation of every light (punctual, sun cone, emissive triangles by
//               power, analytic area lights, environment by luminance × solid angle), MIS (power
//               heuristic) where a light can be both sampled and hit. Indirect light either
//               - cache (cache_stage.cpp, gather.cpp, lightmap_cache.cpp): a direct pass, then bounce
//                 passes along the direct pass's kept rays that read the previous pass's lightmap where
//                 they hit a lightmapped front face (and go on as paths elsewhere), until a pass adds
//                 under 0.5% of E (the rest extrapolated), then a final gather in which each texel samples
//                 until its relative noise is under `noise`; or
//               - path (path_stage.cpp, integrator.cpp): `samples` cosine-weighted paths per texel for
//                 `bounces` inter-reflections, Russian roulette after the third bounce.
//               AO from the first segment
//   5 denoise   post.cpp: edge-aware à-trous filter of the indirect light, guided by normal and position,
//               within one region, and with the cache by each texel's measured noise (on by default; the
//               cache also filters each pass's lightmap)
//   6 dilate    post.cpp: valid texels into invalid texels of their chart and `padding` rings around each
//               chart
//   7 seams     post.cpp: texels on the two sides of a seam (one edge in 3-D, two in UV) are made to agree
// write_lightmap_exr() and write_debug_exr() (exr.cpp) write a page; surface.cpp answers what lies at a hit (triangle,
// material). Irradiance E is incident (emitters do not include their own emission); exitant diffuse radiance is
// albedo/π × E. Units: docs/formats.md "Units and conventions".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/core/progress.h"
#include "kiln/core/result.h"
#include "kiln/probes/environment.h"
#include "kiln/scene/scene.h"

namespace kiln::bake {

// The typical emitters of real-time engines, given in the bake config. They emit radiance L from their
// surface, are sampled by next-event estimation and are invisible to other rays (they cast no shadow and
// are not seen in reflections), as area lights are in Unity and Bakery.
enum class AreaLightType { sphere, rectangle, disk, tube };
std::string_view to_string(AreaLightType type);

struct AreaLight {
  AreaLightType type = AreaLightType::sphere;
  std::string name;
  glm::vec3 radiance{1.0f};             // linear RGB radiance of the emitting surface
  glm::vec3 position{0.0f};             // sphere, disk and rectangle: centre; tube: one end of its axis
  glm::vec3 end{0.0f, 1.0f, 0.0f};      // tube: the other end of its axis
  glm::vec3 normal{0.0f, -1.0f, 0.0f};  // disk: the emitting side (unit)
  glm::vec3 edge_u{1.0f, 0.0f, 0.0f};   // rectangle: the two full edge vectors from one corner to the next;
  glm::vec3 edge_v{0.0f, 0.0f, 1.0f};   //   it emits towards cross(edge_u, edge_v) (and back when two_sided)
  float radius = 0.1f;                  // sphere, disk, tube; metres
  bool two_sided = false;               // disk and rectangle
};

struct Page;

// How indirect light is computed (stage 4).
enum class Indirect {
  cache,  // a direct pass, then bounce passes whose rays end at the previous pass's lightmap
  path,   // every sample a path traced to its end: the reference the cache is measured against
};
std::string_view to_string(Indirect indirect);

// What each texel keeps of the direction light arrives from (--directional, directional.h).
enum class Directional {
  none,
  sh,        // per channel, the first moment of the cosine-weighted incident radiance (RGB L0 + L1)
  dominant,  // the same of the luminance: one dominant direction and its directionality
};
std::string_view to_string(Directional directional);

inline constexpr int kAutoBounces = -1;  // BakeOptions::bounces: passes until one adds under 2% (the rest extrapolated)

struct BakeOptions {
  Indirect indirect = Indirect::cache;
  int samples = 64;                // most hemisphere samples per texel and pass, spread over its texel_samples points
                                   // (path: exactly this many paths per texel)
  int min_samples = 16;            // cache: fewest samples per texel and pass
  float noise = 0.02f;             // cache: a texel stops sampling once its E's relative standard error is under this
  int bounces = kAutoBounces;      // diffuse inter-reflections after the direct light (0 = direct only)
  int texel_samples = 4;           // surface points per texel
  std::uint32_t seed = 0;          // the same seed gives the same lightmaps, whatever the thread count
  int validity_rays = 8;           // per surface point (cache: the direct pass's first rays); 0: no test
  float backface_fraction = 0.5f;  // a point is inside geometry when more of its rays than this see back faces
  float ao_distance = 0.0f;        // metres; > 0 bakes the ao layer
  float ao_falloff = 0.0f;         // 0: μ = 0 for any hit within ao_distance; k > 0: μ = (d / ao_distance)^k
  float sun_angle_degrees = 0.0f;  // angular diameter of every directional light (0.53 is the real sun)
  glm::vec3 sky{0.0f};             // constant sky radiance, used when there is no environment map
  std::shared_ptr<const probes::EquirectMap> environment;  // equirectangular radiance map, or null
  float environment_intensity = 1.0f;
  float environment_rotation_degrees = 0.0f;  // about +Y
  std::vector<AreaLight> area_lights;
  std::vector<scene::Light> punctual_lights;  // more point/spot/directional lights besides the scene's (a sun)
  // Names of punctual lights to bake as mixed lights, besides those the scene marks (scene::Light::mixed):
  // their direct light is left out of E and their shadows go to Page::shadowmask (cache only).
  std::vector<std::string> mixed_lights;
  bool dilate = true;
  bool stitch_seams = true;
  int seam_iterations = 32;
  Directional directional = Directional::none;  // cache only
  bool denoise = true;               // the edge-aware filter of the indirect light (and, cache, of each pass)
  float hard_angle_degrees = 60.0f;  // seams between faces further apart than this are creases: not stitched
  int threads = 0;                   // 0: all cores
  ProgressFn progress;  // stages "bake: direct", "bake: bounce K", "bake: final pass" (cache) or "bake: validity",
                        // "bake: light" (path), then "bake: post"
  // Called with every page after the light stage and after each post pass that runs, with the stage's
  // number and name ("4-light", "5-denoise", "6-dilate", "7-seams"): what --debug-dir writes.
  std::function<void(std::string_view stage, const std::vector<Page>& pages)> on_stage;
};

// One lightmap page. Texel (x, y) is index y * width + x, row 0 at v = 0 (glTF).
enum class TexelState : std::uint8_t {
  empty = 0,    // outside every chart (0 unless dilation reached it)
  valid = 1,    // covered and baked
  invalid = 2,  // covered, but inside geometry: its value comes from dilation
  dilated = 3,  // padding filled from its chart by dilation
};

struct Page {
  int width = 0, height = 0;
  std::vector<glm::vec3> irradiance;  // E = direct + indirect
  std::vector<glm::vec3> direct;
  std::vector<glm::vec3> indirect;
  std::vector<glm::vec3> sky;  // cache: the environment's part of direct (what gather rays that escaped brought)
  std::vector<float> ao;  // empty unless ao_distance > 0
  // --directional: per texel and channel c, column c = M_c / E_c, the mean direction (world space) the
  // channel's light arrives from weighted by its cosine-weighted radiance, its length the directionality
  // (0 for light from all around, 1 for one direction); measured before denoising. Empty otherwise.
  std::vector<glm::mat3> direction;
  // Mixed lights: channel c (0–3) holds the visibility of the light given that channel (MixedLight), from 0
  // (shadowed) to 1: the share of its unshadowed direct light that reaches the texel's points, soft under a
  // sun's cone. 0 where no light of the channel reaches the texel. Empty without mixed lights.
  std::vector<glm::vec4> shadowmask;
  std::vector<TexelState> state;
  std::vector<std::int32_t> chart;  // the chart of each texel (-1: none), for debugging and the runtime
  std::vector<glm::vec3> position;  // mean world position of the surface points baked (valid texels)
  std::vector<glm::vec3> normal;    // their mean shading normal, unit (valid texels; 0 elsewhere)
  std::vector<float> noise;         // cache: the relative standard error of E reached (valid texels)
  std::vector<float> indirect_noise;  // cache: the indirect estimate's share of it (its standard error ÷ E)
  std::vector<float> samples;       // hemisphere samples spent on the texel over every pass
  // Valid texels of one chart joined through valid neighbours (4-connected), never through a texel that
  // touches geometry (some of its points inside it or cut off by it): the denoiser and the cache never
  // mix two regions, so light cannot cross a wall that a chart runs under. -1: no region (not valid, or
  // touching geometry).
  std::vector<std::int32_t> region;
};

struct BakeStats {
  std::size_t texels = 0;  // covered by a chart
  std::size_t valid_texels = 0;
  std::size_t invalid_texels = 0;  // covered but inside geometry
  std::size_t sample_points = 0;
  std::size_t invalid_points = 0;   // inside geometry
  std::size_t far_side_points = 0;  // cut off from their texel's centre by geometry (a wall the texel spans)
  std::uint64_t rays = 0;           // every ray traced (validity, paths, shadows)
  std::uint64_t closest_rays = 0;   // of which closest-hit (validity, path segments)
  std::uint64_t shadow_rays = 0;    // and occlusion (shadow rays, texel side tests)
  std::uint64_t samples = 0;        // hemisphere samples over every pass and point
  int passes = 0;                   // cache: bounce passes run, the final one included
  std::vector<double> pass_energy;  // cache: the share of E each bounce pass added (mean over texels)
  struct Noise {
    double median = 0.0, p90 = 0.0, p99 = 0.0;
  } noise;                     // cache: the relative standard error of E reached, over valid texels
  double seconds = 0.0;        // wall time of bake_lightmaps
  // The stages whose work is tracing (validity and light; direct and final with the cache, whose bounce
  // passes read the cache instead): their time and rays.
  double trace_seconds = 0.0;
  std::uint64_t trace_rays = 0;
  std::vector<std::pair<std::string, double>> stages;  // seconds per stage, in order
  double rays_per_second() const { return trace_seconds > 0 ? double(trace_rays) / trace_seconds : 0.0; }
};

// A light baked as mixed: E holds its bounce light only, and Page::shadowmask channel `channel` its
// visibility; a runtime adds its direct light per pixel, unshadowed × the shadowmask. Lights that reach a
// common texel take different channels (a greedy colouring in light order); one that finds all four taken
// is baked into E instead, with a warning, and has channel -1.
struct MixedLight {
  scene::Light light;
  int channel = -1;
};

struct Lightmaps {
  std::vector<Page> pages;
  BakeStats stats;
  std::vector<MixedLight> mixed;  // in the order of the scene's lights, then BakeOptions::punctual_lights
  std::vector<std::string> warnings;
};

// Bakes every page of `atlas`, whose mesh m is scene instance `instance_of_mesh[m]`. Fails with
// ErrorCode::usage for bad options, ErrorCode::cancelled when `progress` returns false, ErrorCode::internal
// when Embree fails.
Result<Lightmaps> bake_lightmaps(const scene::Scene& scene, const atlas::Atlas& atlas,
                                 std::span<const std::size_t> instance_of_mesh, const BakeOptions& options);

// Writes a page as OpenEXR, half float, ZIP: R, G, B = E and the layers direct.R/G/B, indirect.R/G/B and,
// when baked, ao.Y and shadowmask.R/G/B/A; with `directional`, its layers (shR/shG/shB.X/Y/Z or
// dominant.X/Y/Z, directional.h).
// Non-finite values (there should be none) are written as 0 and counted in the error.
Result<void> write_lightmap_exr(const Page& page, const std::filesystem::path& path,
                                Directional directional = Directional::none);

// Writes every layer of a page as 32-bit float OpenEXR, unclamped, for looking at a bake's stages: R, G, B
// = E, direct, indirect, ao (when baked), position.X/Y/Z, normal.X/Y/Z, state.Y, chart.Y (-1: none),
// noise.Y and samples.Y.
Result<void> write_debug_exr(const Page& page, const std::filesystem::path& path);

}  // namespace kiln::bake
