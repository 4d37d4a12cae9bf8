// kiln/bake/directional.h — irradiance for a normal other than the one baked (a normal map's), from a
// texel's E and its moment (--directional; docs/bake.md#directional-lightmaps).
//
// The bake measures, per texel and channel, E = ∫ L(ω) (n·ω) dω and the first moment of the same
// cosine-weighted radiance, M = ∫ L(ω) (n·ω) ω dω, by the same rays; it keeps m = M / E, a direction whose
// length (the directionality) is 2/3 for a sky uniform over the hemisphere and 1 for light from one
// direction. The reconstruction reads the texel's light as a share α from one direction s (a sun or a
// small lamp) and 1 − α from a sky uniform over the hemisphere above n, the two whose moments sum to m:
//
//   m = (1 − α) (2/3) n + α s,   |s| = 1
//   w(n') = (1 − α) (1 + n·n') / 2 + α max(0, n'·s) / max(n·s, 1/4)
//   E(n') = E w(n') / w(n)
//
// It is exact for a sun or a point light within 75.5° of n (acos 1/4; beyond, the sun's gain is that of
// 75.5°, so that a direction which noise made cannot blow up) and for a uniform sky over a plane, gives E
// at n' = n, and is never negative. What it cannot hold: two lights from different directions read as one
// between them, and a sky blocked on one side as a sky plus a sun.
#pragma once

#include <glm/glm.hpp>

namespace kiln::bake {

struct DirectionalFit {
  float alpha = 0.0f;        // the share of E from one direction
  glm::vec3 direction{0.0f};  // that direction s (unit; n when alpha is 0)
};

// The fit of one channel's moment m (= M / E) at a texel whose normal is n (unit).
DirectionalFit fit_directional(const glm::vec3& m, const glm::vec3& n);

// E(n') for the shading normal n' (unit), from E at n and the fit.
float reconstruct_irradiance(float e, const DirectionalFit& fit, const glm::vec3& n, const glm::vec3& n_shading);

}  // namespace kiln::bake
