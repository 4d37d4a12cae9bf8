// The split-sum DFG table. Half vectors are drawn from GGX, pdf(l) = D(h)(n·h) / (4 v·h), so that the
// estimator of ∫ D·V·(n·l) g dω is the sample mean of 4·V·(n·l)(v·h)/(n·h) · g — D cancels (Karis 2013,
// with Heitz 2014's height-correlated visibility in place of the separable Smith G).
#include "kiln/probes/dfg.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <tbb/parallel_for.h>

#include "kiln/core/sampling.h"

namespace kiln::probes {

using sampling::radical_inverse;

namespace {

// The GGX half vectors of a Hammersley set for one α: cos²θ_h = (1 − u) / (1 + (α² − 1) u). They are the
// same for every n·v of a row, so compute_dfg draws them once per row.
std::vector<glm::dvec3> ggx_half_vectors(double alpha, int samples) {
  const double a2 = alpha * alpha;
  std::vector<glm::dvec3> h(samples);
  for (int i = 0; i < samples; ++i) {
    const double u1 = (i + 0.5) / samples, u2 = radical_inverse(std::uint32_t(i));
    const double cos_h = std::sqrt((1.0 - u1) / (1.0 + (a2 - 1.0) * u1));
    const double sin_h = std::sqrt(std::max(0.0, 1.0 - cos_h * cos_h)), phi = 2.0 * M_PI * u2;
    h[i] = {sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h};
  }
  return h;
}

glm::dvec2 dfg_from_half_vectors(double nv, double alpha, const std::vector<glm::dvec3>& halves) {
  nv = std::clamp(nv, 1e-4, 1.0);
  const double a2 = alpha * alpha;
  const glm::dvec3 v(std::sqrt(1.0 - nv * nv), 0.0, nv);
  const double view_term = std::sqrt(nv * nv * (1.0 - a2) + a2);
  double a = 0.0, b = 0.0;
  for (const glm::dvec3& h : halves) {
    const double vh = glm::dot(v, h);
    const double nl = 2.0 * vh * h.z - v.z;  // (2 (v·h) h − v)·n
    if (nl <= 0.0 || vh <= 0.0) continue;
    const double vis = 0.5 / (nl * view_term + nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
    const double weight = 4.0 * vis * nl * vh / h.z;
    const double x = 1.0 - vh, x2 = x * x;
    const double fc = x2 * x2 * x;  // (1 − v·h)⁵
    a += (1.0 - fc) * weight;
    b += fc * weight;
  }
  return glm::dvec2(a, b) / double(halves.size());
}

}  // namespace

glm::dvec2 dfg_entry(double nv, double roughness, int samples) {
  const double alpha = roughness * roughness;
  return dfg_from_half_vectors(nv, alpha, ggx_half_vectors(alpha, samples));
}

DfgLut compute_dfg(int width, int height, int samples) {
  DfgLut lut;
  lut.width = width;
  lut.height = height;
  lut.texels.resize(std::size_t(width) * height);
  tbb::parallel_for(0, height, [&](int j) {
    const double roughness = (j + 0.5) / height, alpha = roughness * roughness;
    const std::vector<glm::dvec3> halves = ggx_half_vectors(alpha, samples);
    for (int i = 0; i < width; ++i)
      lut.texels[std::size_t(j) * width + i] = glm::vec2(dfg_from_half_vectors((i + 0.5) / width, alpha, halves));
  });
  return lut;
}

}  // namespace kiln::probes
