// Private to kiln::bake: stages 3 and 4 at one surface point — validity, and the irradiance estimate.
#pragma once

#include <cstdint>
#include <functional>

#include <glm/glm.hpp>

#include "kiln/bake/bake.h"
#include "lights.h"
#include "surface.h"
#include "tracer.h"

namespace kiln::bake::detail {

struct PointEstimate {
  glm::vec3 direct{0.0f};    // light arriving straight from emitters, sky and environment
  glm::vec3 indirect{0.0f};  // light after 1 … bounces diffuse reflections
  float ao = 0.0f;           // (1/π) ∫ μ(d) cosθ dω
};

class Integrator {
 public:
  Integrator(const SceneSurfaces& surfaces, const Tracer& tracer, const LightSet& lights, const BakeOptions& options)
      : surfaces_(surfaces), tracer_(tracer), lights_(lights), options_(options) {}

  // False when more than options.backface_fraction of the hits of `validity_rays` cosine-weighted rays
  // over the geometric normal are back faces of single-sided surfaces: the point lies inside geometry.
  bool valid(const SurfacePoint& sp, std::uint32_t stream, RayCount& rays) const;

  // The mean over `paths` paths of E at the point (each path: next-event estimation at every vertex,
  // cosine-weighted continuation, MIS on emitter hits, Russian roulette after the third bounce).
  // `keep_going` is asked every 256 paths; when it says no, the estimate stops early (and is discarded).
  PointEstimate estimate(const SurfacePoint& sp, std::uint32_t stream, int paths, RayCount& rays,
                         const std::function<bool()>& keep_going) const;

 private:
  const SceneSurfaces& surfaces_;
  const Tracer& tracer_;
  const LightSet& lights_;
  const BakeOptions& options_;
};

}  // namespace kiln::bake::detail
