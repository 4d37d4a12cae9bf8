// The split-sum DFG table against a brute-force quadrature of the same integrals over the hemisphere of
// light directions (no importance sampling, no shared code): within 0.005, as the issue asks.
#include <cmath>

#include <gtest/gtest.h>

#include "kiln/probes/dfg.h"

namespace kiln::probes {
namespace {

// A = ∫ D V (1 − Fc) n·l dω and B = ∫ D V Fc n·l dω by the midpoint rule in (θ_l, φ_l).
glm::dvec2 brute_force(double nv, double roughness) {
  const double alpha = roughness * roughness, a2 = alpha * alpha;
  const glm::dvec3 v(std::sqrt(1.0 - nv * nv), 0.0, nv);
  const int n_theta = 2048, n_phi = 1024;
  const double dt = 0.5 * M_PI / n_theta, dp = 2.0 * M_PI / n_phi;
  double a = 0.0, b = 0.0;
  for (int i = 0; i < n_theta; ++i) {
    const double t = (i + 0.5) * dt, st = std::sin(t), nl = std::cos(t);
    for (int j = 0; j < n_phi; ++j) {
      const double p = (j + 0.5) * dp;
      const glm::dvec3 l(st * std::cos(p), st * std::sin(p), nl);
      const glm::dvec3 h = glm::normalize(l + v);
      const double nh = h.z, vh = glm::dot(v, h);
      const double d = a2 / (M_PI * std::pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
      const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) + nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
      const double fc = std::pow(1.0 - vh, 5.0);
      const double w = d * vis * nl * st * dt * dp;
      a += (1.0 - fc) * w;
      b += fc * w;
    }
  }
  return {a, b};
}

TEST(Dfg, MatchesBruteForceQuadrature) {
  for (double roughness : {0.3, 0.5, 0.75, 1.0}) {
    for (double nv : {0.1, 0.3, 0.6, 0.95}) {
      glm::dvec2 want = brute_force(nv, roughness), got = dfg_entry(nv, roughness, kDefaultDfgSamples);
      EXPECT_NEAR(got.x, want.x, 0.005) << "scale at n·v " << nv << ", roughness " << roughness;
      EXPECT_NEAR(got.y, want.y, 0.005) << "bias at n·v " << nv << ", roughness " << roughness;
    }
  }
}

TEST(Dfg, TableLayoutAndBounds) {
  DfgLut lut = compute_dfg(16, 8, 256);
  ASSERT_EQ(lut.texels.size(), 16u * 8u);
  for (int j = 0; j < lut.height; ++j)
    for (int i = 0; i < lut.width; ++i) {
      const glm::vec2 t = lut.at(i, j);
      EXPECT_GE(t.x, 0.0f);
      EXPECT_GE(t.y, 0.0f);
      EXPECT_LE(t.x + t.y, 1.0f + 1e-3f);  // F₀ = 1 reflects at most everything
    }
  // Column 5, row 3 is n·v = 5.5/16 at roughness 3.5/8.
  EXPECT_NEAR(lut.at(5, 3).x, dfg_entry(5.5 / 16, 3.5 / 8, 256).x, 1e-6);
}

}  // namespace
}  // namespace kiln::probes
