// Irradiance from a grid of probes, weighted by their baked visibility (volume.h).
#include "kiln/probes/volume.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace kiln::probes {

namespace {

glm::vec2 sign_not_zero(const glm::vec2& v) { return {v.x >= 0.0f ? 1.0f : -1.0f, v.y >= 0.0f ? 1.0f : -1.0f}; }

// Chebyshev's upper bound on the chance that the surface towards x lies beyond r, cubed (sharper falloff).
double chebyshev(const glm::vec2& m, double r) {
  if (r <= m.x) return 1.0;
  const double variance = std::max(1e-6, double(m.y) - double(m.x) * double(m.x));
  const double d = r - double(m.x);
  const double p = variance / (variance + d * d);
  return p * p * p;
}

}  // namespace

glm::vec2 octahedral_encode(const glm::vec3& d) {
  glm::vec2 p = glm::vec2(d.x, d.y) / (std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z));
  if (d.z < 0.0f) p = (1.0f - glm::abs(glm::vec2(p.y, p.x))) * sign_not_zero(p);
  return p * 0.5f + 0.5f;
}

glm::vec3 octahedral_decode(const glm::vec2& uv) {
  const glm::vec2 p = uv * 2.0f - 1.0f;
  glm::vec3 d(p.x, p.y, 1.0f - std::fabs(p.x) - std::fabs(p.y));
  if (d.z < 0.0f) {
    const glm::vec2 folded = (1.0f - glm::abs(glm::vec2(d.y, d.x))) * sign_not_zero(glm::vec2(d.x, d.y));
    d.x = folded.x;
    d.y = folded.y;
  }
  return glm::normalize(d);
}

glm::vec2 visibility_moments(const ProbeVolume& volume, const VolumeProbe& probe, const glm::vec3& direction) {
  const int n = volume.visibility_size;
  const glm::vec2 uv = octahedral_encode(direction) * float(n) - 0.5f;
  const int x0 = int(std::floor(uv.x)), y0 = int(std::floor(uv.y));
  const float fx = uv.x - float(x0), fy = uv.y - float(y0);
  auto at = [&](int x, int y) {
    return probe.moments[std::size_t(std::clamp(y, 0, n - 1)) * std::size_t(n) + std::size_t(std::clamp(x, 0, n - 1))];
  };
  return (1.0f - fy) * ((1.0f - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1.0f - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

glm::dvec3 volume_irradiance(const ProbeVolume& volume, const glm::vec3& x, const glm::vec3& n, bool use_visibility) {
  const glm::ivec3 c = volume.counts;
  if (c.x < 1 || c.y < 1 || c.z < 1 || volume.probes.size() != std::size_t(c.x) * c.y * c.z) return glm::dvec3(0.0);
  const glm::vec3 g = glm::clamp((x - volume.origin) / volume.spacing, glm::vec3(0.0f), glm::vec3(c - 1));
  const glm::ivec3 base = glm::min(glm::ivec3(glm::floor(g)), glm::max(c - 2, glm::ivec3(0)));
  const glm::vec3 f = g - glm::vec3(base);
  const float bias = 0.1f * std::min(volume.spacing.x, std::min(volume.spacing.y, volume.spacing.z));
  const glm::vec3 seen_from = x + n * bias;
  const bool visibility = use_visibility && volume.visibility_size > 0;
  glm::dvec3 sum(0.0), fallback(0.0);
  double total = 0.0, fallback_total = 0.0;
  for (int k = 0; k < 8; ++k) {
    const glm::ivec3 o(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    const glm::ivec3 at = glm::min(base + o, c - 1);
    const VolumeProbe& p = volume.probes[std::size_t(at.x) + std::size_t(c.x) * (std::size_t(at.y) + std::size_t(c.y) * at.z)];
    if (!p.valid) continue;
    // Floored, so that the cell's other valid probes still answer at the spot of an invalid one.
    const glm::vec3 t = glm::mix(glm::vec3(1.0f) - f, f, glm::vec3(o));
    const double trilinear = std::max(1e-4, double(t.x) * t.y * t.z);
    const glm::dvec3 e = irradiance(p.sh, glm::dvec3(n));
    fallback += trilinear * e;
    fallback_total += trilinear;
    const glm::vec3 to_probe = p.position - x;
    const float length = glm::length(to_probe);
    const double facing = length > 0.0f ? 0.5 * (1.0 + double(glm::dot(n, to_probe / length))) : 1.0;
    double w = trilinear * (facing * facing + 0.2);
    if (visibility && !p.moments.empty()) {
      const glm::vec3 from_probe = seen_from - p.position;
      const float r = glm::length(from_probe);
      if (r > 0.0f) w *= chebyshev(visibility_moments(volume, p, from_probe / r), double(r));
    }
    sum += w * e;
    total += w;
  }
  if (total > 1e-12) return sum / total;
  return fallback_total > 0.0 ? fallback / fallback_total : glm::dvec3(0.0);
}

glm::dvec3 nearest_probes_irradiance(const ProbeVolume& volume, const glm::vec3& x, const glm::vec3& n, int count) {
  std::vector<std::pair<float, const VolumeProbe*>> near;
  for (const auto& p : volume.probes)
    if (p.valid) near.push_back({glm::distance(p.position, x), &p});
  const std::size_t k = std::min(near.size(), std::size_t(std::max(0, count)));
  std::partial_sort(near.begin(), near.begin() + std::ptrdiff_t(k), near.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  glm::dvec3 sum(0.0);
  double total = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double w = 1.0 / std::max(1e-6, double(near[i].first) * near[i].first);
    sum += w * irradiance(near[i].second->sh, glm::dvec3(n));
    total += w;
  }
  return total > 0.0 ? sum / total : glm::dvec3(0.0);
}

}  // namespace kiln::probes
