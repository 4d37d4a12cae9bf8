// The split-sum DFG table. Half vectors are drawn from GGX, pdf(l) = D(h)(n·h) / (4 v·h), so that the
// estimator of ∫ D·V·(n·l) g dω is the sample mean of 4·V·(n·l)(v·h)/(n·h) · g — D cancels (Karis 2013,
// with Heitz 2014's height-correlated visibility in place of the separable Smith G).
#include "kiln/probes/dfg.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_for.h>

#include "kiln/core/sampling.h"

namespace kiln::probes {

using sampling::radical_inverse;

glm::dvec2 dfg_entry(double nv, double roughness, int samples) {
  nv = std::clamp(nv, 1e-4, 1.0);
  const double alpha = roughness * roughness, a2 = alpha * alpha;
  const glm::dvec3 v(std::sqrt(1.0 - nv * nv), 0.0, nv);
  double a = 0.0, b = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double u1 = (i + 0.5) / samples, u2 = radical_inverse(std::uint32_t(i));
    // GGX half vector: cos²θ_h = (1 − u) / (1 + (α² − 1) u).
    const double cos_h = std::sqrt((1.0 - u1) / (1.0 + (a2 - 1.0) * u1));
    const double sin_h = std::sqrt(std::max(0.0, 1.0 - cos_h * cos_h)), phi = 2.0 * M_PI * u2;
    const glm::dvec3 h(sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h);
    const double vh = glm::dot(v, h);
    const glm::dvec3 l = 2.0 * vh * h - v;
    const double nl = l.z;
    if (nl <= 0.0 || vh <= 0.0) continue;
    const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) + nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
    const double weight = 4.0 * vis * nl * vh / cos_h;
    const double fc = std::pow(1.0 - vh, 5.0);
    a += (1.0 - fc) * weight;
    b += fc * weight;
  }
  return glm::dvec2(a, b) / double(samples);
}

DfgLut compute_dfg(int width, int height, int samples) {
  DfgLut lut;
  lut.width = width;
  lut.height = height;
  lut.texels.resize(std::size_t(width) * height);
  tbb::parallel_for(0, height, [&](int j) {
    const double roughness = (j + 0.5) / height;
    for (int i = 0; i < width; ++i) {
      lut.texels[std::size_t(j) * width + i] = glm::vec2(dfg_entry((i + 0.5) / width, roughness, samples));
    }
  });
  return lut;
}

}  // namespace kiln::probes
