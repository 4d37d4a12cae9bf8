// The reconstruction of directional lightmaps (directional.h).
#include "kiln/bake/directional.h"

#include <algorithm>
#include <cmath>

namespace kiln::bake {

namespace {

constexpr float kSkyMoment = 2.0f / 3.0f;  // |m| of a sky uniform over the hemisphere (m = 2/3 n)
// A direction further than acos(0.25) = 75.5° from n counts as that far in the sun's term: the gain a
// normal map can get from a grazing direction stays bounded where noise, not a sun, made the direction.
constexpr float kGrazingCos = 0.25f;

}  // namespace

DirectionalFit fit_directional(const glm::vec3& m, const glm::vec3& n) {
  // With β = 1 − α: |m − (2/3) β n|² = (1 − β)², a quadratic in β whose smaller root in [0, 1] is the sky's
  // share (the larger one puts the sun below the horizon).
  const float p = glm::dot(m, n), q = std::min(1.0f, glm::dot(m, m));
  const float a2 = kSkyMoment * kSkyMoment;
  const float qa = 1.0f - a2, qb = 2.0f - 2.0f * kSkyMoment * p, qc = 1.0f - q;  // qa β² − qb β + qc = 0
  const float disc = std::max(0.0f, qb * qb - 4.0f * qa * qc);
  const float beta = std::clamp((qb - std::sqrt(disc)) / (2.0f * qa), 0.0f, 1.0f);
  DirectionalFit fit;
  fit.alpha = 1.0f - beta;
  const glm::vec3 s = m - kSkyMoment * beta * n;
  const float len = glm::length(s);
  fit.direction = fit.alpha > 1e-4f && len > 1e-6f ? s / len : n;
  if (fit.alpha <= 1e-4f) fit.alpha = 0.0f;
  return fit;
}

float reconstruct_irradiance(float e, const DirectionalFit& fit, const glm::vec3& n, const glm::vec3& n_shading) {
  // The light as a function of the normal, up to a scale, divided by its value at n.
  const float floor = std::max(kGrazingCos, glm::dot(n, fit.direction));
  auto shape = [&](const glm::vec3& normal) {
    return (1.0f - fit.alpha) * 0.5f * (1.0f + glm::dot(n, normal)) +
           fit.alpha * std::max(0.0f, glm::dot(normal, fit.direction)) / floor;
  };
  const float at_n = shape(n);
  return at_n > 0.0f ? e * shape(n_shading) / at_n : e;
}

}  // namespace kiln::bake
