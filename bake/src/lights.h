// Private to kiln::bake: stage 4's emitters and how each is sampled.
//
// Next-event estimation takes one sample of every light at a shading point and returns its irradiance
// contribution L·cosθ/pdf (visibility included, one shadow ray each):
//   point, spot       E = I·cosθ/d² × glTF's range window × the spot's smooth cone falloff
//   directional       E₀·cosθ, or a cone of directions of the sun's angular diameter (soft shadows)
//   emissive triangles one triangle picked by power from a Vose alias table, a point uniform by area,
//                     pdf_ω = pdf_A·d²/|cosθ_light|
//   sphere            uniform in the cone the sphere subtends (pdf 1/(2π(1 − cosθmax)))
//   rectangle, disk   uniform by area; tube: uniform over the capsule's area (only its front half counts)
//   environment map   a texel picked ∝ luminance × solid angle (marginal rows, conditional columns),
//                     pdf_ω = pdf_uv / (2π² sinθ)
// Emissive triangles and the environment can also be reached by cosine-sampled rays; both estimators
// are weighted by the power heuristic (Veach 1997), so the integrator asks `*_pdf` for the other side.
//
// Sampling and tracing are separate steps: `sample` appends each light's shadow ray with the value it
// carries, and trace_shadow_rays traces a whole batch at once. The integrator samples a wave of paths'
// vertices in one loop and traces their shadow rays in the next, so the arithmetic of independent
// samples overlaps instead of waiting behind each ray.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "directions.h"
#include "kiln/bake/bake.h"
#include "kiln/core/sampling.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake::detail {

// Sampler dimension pairs of one path vertex (see LightSet::estimate and the integrator).
inline constexpr std::uint32_t kPairsPerVertex = 64;
enum Slot : std::uint32_t {
  kSlotDirection = 0,
  kSlotPickAndRoulette,
  kSlotEmissivePoint,
  kSlotEnvironment,
  kSlotSun,
  kSlotAreaLights
};

// The samplers of one path vertex's dimension pairs for one stream: built once per wave of paths and
// vertex depth, not once per sample.
struct VertexSamplers {
  VertexSamplers(std::uint32_t sampler_seed, std::uint32_t path_stream, std::uint32_t vertex)
      : seed(sampler_seed),
        stream(path_stream),
        base(vertex * kPairsPerVertex),
        direction(seed, stream, base + kSlotDirection),
        pick_and_roulette(seed, stream, base + kSlotPickAndRoulette),
        emissive_point(seed, stream, base + kSlotEmissivePoint),
        environment(seed, stream, base + kSlotEnvironment),
        sun(seed, stream, base + kSlotSun) {}
  std::uint32_t seed, stream, base;
  sampling::Sampler2D direction, pick_and_roulette, emissive_point, environment, sun;
};

// A light sample whose shadow ray is still to be traced: `value` (irradiance × the caller's weight) is
// added to accumulator `slot` unless something lies on origin + t·direction, t ∈ (0, t_max).
struct ShadowRay {
  glm::vec3 origin, direction;
  float t_max;
  glm::vec3 value;
  std::uint32_t slot;
};

// Traces every ray of the batch and adds the value of each unblocked one to sums[ray.slot], and with
// `moments` value_c × its direction to column c of moments[ray.slot].
void trace_shadow_rays(const Tracer& tracer, const std::vector<ShadowRay>& batch, glm::vec3* sums, RayCount& rays,
                       glm::mat3* moments = nullptr);

// value_c × ω in column c: one sample's share of PointSamples::moment.
inline glm::mat3 moment_of(const glm::vec3& value, const glm::vec3& omega) {
  return glm::mat3(value.r * omega, value.g * omega, value.b * omega);
}

// Vose's alias method: O(1) sampling of a discrete distribution.
class AliasTable {
 public:
  AliasTable() = default;
  explicit AliasTable(const std::vector<double>& weights);
  std::size_t size() const { return cells_.size(); }
  // u in [0, 1): the picked index.
  std::size_t sample(float u) const {
    const float x = u * float(cells_.size());
    const std::size_t i = std::min(std::size_t(x), cells_.size() - 1);
    return x - float(i) < cells_[i].probability ? i : cells_[i].alias;
  }
  double pdf(std::size_t i) const { return pmf_[i]; }

 private:
  struct Cell {
    float probability;  // of keeping this cell's own index
    std::uint32_t alias;
  };
  std::vector<Cell> cells_;
  std::vector<double> pmf_;
};

// Rec. 709 luminance of linear RGB.
inline float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

inline float power_heuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

// Which point, spot and directional lights a sample takes: all of them (a path's later vertices), those
// baked into E (a texel's own point: a mixed light's direct light goes to the shadowmask instead), or none
// (see punctual_is_deterministic).
enum class Punctual { all, baked, none };

// Whether a point, spot or directional light can light a point at all, shadows aside: in front of the face
// (for a sun, some direction of its cone, whose half-angle has sine `sun_sin_max`), within the light's
// range and the spot's cone.
bool light_reaches(const scene::Light& light, float sun_sin_max, const glm::vec3& position,
                   const glm::vec3& geometric_normal);

class LightSet {
 public:
  // `mixed_channel`: per punctual light (punctual()), its shadowmask channel, or -1 for a light baked into
  // E; empty when no light is mixed.
  LightSet(const SceneSurfaces& surfaces, const BakeOptions& options, std::vector<int> mixed_channel = {});

  // One sample of every light at `sp` (normals on the side being lit); the vertex's samplers and `index`
  // choose the sample. Appends one shadow ray per light that can reach the point, its value scaled by
  // `weight`, for accumulator `slot`.
  void sample(const SurfacePoint& sp, const VertexSamplers& samplers, std::uint32_t index, const glm::vec3& weight,
              std::uint32_t slot, std::vector<ShadowRay>& out, Punctual punctual = Punctual::all) const;
  // sample() and its shadow rays traced at once: the irradiance estimate. Adds the rays to `rays`.
  glm::vec3 estimate(const Tracer& tracer, const SurfacePoint& sp, const VertexSamplers& samplers, std::uint32_t index,
                     RayCount& rays) const;

  // True when every punctual light is a delta light (no sun cone): their estimate at a point is the same
  // for every sample, so it is computed once per point instead of once per path.
  bool punctual_is_deterministic() const { return sun_cos_max_ >= 1.0f; }
  void sample_punctual_all(const SurfacePoint& sp, const glm::vec3& weight, std::uint32_t slot,
                           std::vector<ShadowRay>& out, Punctual punctual = Punctual::all) const;

  // The point, spot and directional lights: the scene's, then BakeOptions::punctual_lights.
  std::size_t punctual_count() const { return punctual_.size(); }
  const scene::Light& punctual(std::size_t k) const { return *punctual_[k]; }
  // Light k's shadowmask channel, or -1 when it is baked into E.
  int mixed_channel(std::size_t k) const { return k < mixed_channel_.size() ? mixed_channel_[k] : -1; }
  bool has_mixed() const {
    return std::any_of(mixed_channel_.begin(), mixed_channel_.end(), [](int c) { return c >= 0; });
  }
  // One sample of light k alone at (u1, u2) (the sun's cone; delta lights ignore them).
  void sample_one(std::size_t k, const SurfacePoint& sp, float u1, float u2, std::vector<ShadowRay>& out) const;
  float sun_sin_max() const { return sun_sin_max_; }

  // Radiance of the environment (map or constant sky) seen along a world direction.
  glm::vec3 environment(const glm::vec3& direction) const;
  // Solid-angle pdf with which `estimate` picks that direction; 0 when the environment is not sampled.
  float environment_pdf(const glm::vec3& direction) const;
  // Solid-angle pdf with which `estimate` picks the hit point on an emissive triangle, seen from a point
  // at `distance` with cos_light = |n_light · ω|.
  float emissive_pdf(std::uint32_t instance, std::uint32_t triangle, float distance, float cos_light) const;

  bool has_emissive_triangles() const { return emissive_table_.size() > 0; }
  std::size_t emissive_triangle_count() const { return emissive_.size(); }

 private:
  // Each appends at most one shadow ray (value × weight, for `slot`) to `out`.
  struct Target {
    const glm::vec3& weight;
    std::uint32_t slot;
    std::vector<ShadowRay>& out;
    // Field by field into the batch (a braced temporary went through the stack and stalled on the copy).
    void push(const glm::vec3& origin, const glm::vec3& direction, float t_max, const glm::vec3& value) const {
      ShadowRay& r = out.emplace_back();
      r.origin = origin;
      r.direction = direction;
      r.t_max = t_max;
      r.value = weight * value;
      r.slot = slot;
    }
  };
  void sample_punctual(const SurfacePoint&, const scene::Light&, const glm::vec3* frame, float u1, float u2,
                       const Target&) const;
  void sample_emissive(const SurfacePoint&, float pick, float u1, float u2, const Target&) const;
  void sample_area(const SurfacePoint&, const AreaLight&, float u1, float u2, const Target&) const;
  void sample_environment(const SurfacePoint&, float u1, float u2, const Target&) const;
  glm::vec3 to_map(const glm::vec3& world) const;
  glm::vec3 from_map(const glm::vec3& map) const;

  const SceneSurfaces& surfaces_;
  const BakeOptions& options_;
  std::vector<const scene::Light*> punctual_;
  std::vector<int> mixed_channel_;
  float sun_cos_max_ = 1.0f, sun_sin_max_ = 0.0f;
  std::vector<std::array<glm::vec3, 2>> sun_frames_;  // per punctual light (scene's, then options'): cone frame

  // What sampling a point on an emissive triangle needs, in one place.
  struct EmissiveTriangle {
    std::uint32_t instance, triangle;
    glm::vec3 p0, e1, e2, normal;
    float pick_per_area;    // P(pick) / area: the area pdf
    bool textured;          // emission varies over the triangle (read it at the point)
    glm::vec3 front, back;  // otherwise the constant emitted radiance on each side
  };
  std::vector<EmissiveTriangle> emissive_;
  AliasTable emissive_table_;
  std::vector<std::vector<float>> emissive_pick_;  // per instance, per triangle: P(pick) / area (0 if none)

  // Environment map distribution over texels: marginal over rows, conditional over columns.
  bool environment_sampled_ = false;
  std::vector<float> row_cdf_;       // height + 1
  std::vector<float> column_cdf_;    // height × (width + 1)
  std::vector<float> texel_pdf_uv_;  // width × height: density over (u, v) ∈ [0, 1]²
  float rotation_cos_ = 1.0f, rotation_sin_ = 0.0f;
};

}  // namespace kiln::bake::detail
