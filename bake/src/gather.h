// Private to kiln::bake: stage 4 with the lightmap cache (BakeOptions::indirect == cache), at one point.
//
// The direct pass estimates the light that arrives straight from emitters, sky and environment: next-event
// estimation of every light plus one cosine-weighted ray per sample, weighted by the power heuristic
// where it reaches the environment or an emitter. Its rays' hits also decide validity (inside()).
//
// A bounce pass gathers the light reflected once by what each cosine-weighted ray hits: where the ray
// hits the front face of a lightmapped surface, the previous pass's lightmap there (albedo/π × E,
// exitant, seen over a cosine-weighted hemisphere: albedo × E); elsewhere (back faces, invalid texels,
// surfaces without a lightmap) the path goes on as the path tracer's does, with next-event estimation at
// each vertex, until it reaches a cached surface, escapes, or ends (Russian roulette after the third
// vertex, at most `bounces` vertices when the count is fixed). Pass k reads the lightmap of pass k − 1,
// so after k passes E holds k bounces. The bounce passes gather along the direct pass's kept rays
// (bounce_kept: no tracing where the cache answers); the final pass along its own direct samples' rays
// (direct() with AlongRays).
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "kiln/bake/bake.h"
#include "lightmap_cache.h"
#include "lights.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake::detail {

// The samples of one point: their sum, and the sums of their luminance and its square (for the noise).
struct PointSamples {
  glm::vec3 sum{0.0f};
  glm::vec3 sky{0.0f};  // of sum, what the rays brought from the environment (constant sky or map)
  double lum = 0.0, lum2 = 0.0;
  // Of bounce samples, the same sums of each sample plus the sky its ray brought instead (the denoiser's
  // noise: the two are filtered together).
  double with_sky = 0.0, with_sky2 = 0.0;
  int count = 0;
  float ao = 0.0f;  // Σ over samples of the AO weight
  // --directional: Σ over samples of value_c · ω (column c for channel c), ω the direction the sample's
  // light arrives from.
  glm::mat3 moment{0.0f};
  int hits = 0;     // rays of the direct pass that hit anything, and of those
  int back = 0;     // the back faces of single-sided surfaces
};

// Where the first direct-light sample of a point went (Gatherer::direct), kept so that the bounce passes
// read the cache at the same place without tracing again (Gatherer::resolve says which way).
struct KeptHit {
  enum class Kind : std::uint8_t {
    none,   // the ray escaped, or left below the face: no bounce light along it
    path,   // a hit the cache has nothing for: the path goes on from `hit`
    cache,  // albedo × the cache over `footprint`
  };
  struct RawHit {
    std::uint32_t instance, triangle;
    float b1, b2;
  };
  union {
    RawHit hit;
    CacheFootprint footprint;
  };
  glm::u16vec3 albedo{0};  // × 1/65535, for `cache`
  Kind kind = Kind::none;
  KeptHit() : hit{0, 0, 0.0f, 0.0f} {}
};

// A point lies inside geometry when more than `fraction` of its rays' hits are back faces of
// single-sided surfaces (the same rule as the path tracer's validity rays).
inline bool inside(const PointSamples& s, float fraction) {
  return s.hits > 0 && float(s.back) > fraction * float(s.hits);
}

// With direct-light samples, the bounce light along the same rays (the final pass): into `out`, reading
// `previous`; `pass` decorrelates the paths that go on.
struct AlongRays {
  std::span<const CachePage> previous;
  int pass = 0;
  PointSamples* out = nullptr;
};

class Gatherer {
 public:
  Gatherer(const SceneSurfaces& surfaces, const Tracer& tracer, const LightSet& lights, const LightmapCache& cache,
           const BakeOptions& options)
      : surfaces_(surfaces), tracer_(tracer), lights_(lights), cache_(cache), options_(options) {}

  // The light of the delta lights (point, spot, sharp sun), the same for every sample: traced once.
  glm::vec3 direct_fixed(const SurfacePoint& sp, RayCount& rays, glm::mat3* moment = nullptr) const;
  // Direct-light samples [first, first + count) at the point, added to `out` (the fixed part excluded
  // when direct_fixed applies); with `along`, the bounce samples along the same rays too.
  void direct(const SurfacePoint& sp, std::uint32_t stream, int first, int count, PointSamples& out,
              RayCount& rays, KeptHit* keep = nullptr, const AlongRays* along = nullptr) const;
  // Once the cache knows which texels it reads (CachePage::Texel::chart): whether the point's kept hit
  // reads the cache, and where, or continues a path.
  void resolve(const SurfacePoint& sp, std::uint32_t stream, std::span<const CachePage> pages, KeptHit& kept) const;
  // One bounce sample along the ray of direct sample 0 at the point, whose hit `kept` holds.
  void bounce_kept(const SurfacePoint& sp, std::uint32_t stream, int pass, const KeptHit& kept,
                   std::span<const CachePage> previous, PointSamples& out, RayCount& rays) const;

  const LightSet& lights() const { return lights_; }
  // Whether delta lights are traced once by direct_fixed instead of per sample.
  bool fixed_direct() const { return lights_.punctual_is_deterministic(); }

 private:
  glm::vec3 first_direction(const SurfacePoint& sp, std::uint32_t stream) const;
  // What a gather ray brings back from its hit: albedo × the cache there, or the path that goes on.
  glm::vec3 gathered(const Hit& hit, const glm::vec3& dir, std::uint32_t pass_stream, std::uint32_t index,
                     std::span<const CachePage> previous, RayCount& rays) const;
  // The light reflected towards a gather ray by what it hit at `hit`, where the cache has nothing:
  // a path from there, whose later vertices may end at the cache.
  glm::vec3 continue_path(const Hit& hit, const glm::vec3& dir, std::uint32_t stream, std::uint32_t index,
                          std::span<const CachePage> previous, RayCount& rays) const;

  const SceneSurfaces& surfaces_;
  const Tracer& tracer_;
  const LightSet& lights_;
  const LightmapCache& cache_;
  const BakeOptions& options_;
};

}  // namespace kiln::bake::detail
