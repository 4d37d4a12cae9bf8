// kiln/probes/dfg.h — the split-sum DFG lookup table (Karis 2013, "Real Shading in Unreal Engine 4").
//
// specular ≈ prefiltered(R, roughness) × (F₀·A + B) with
//   A = ∫ D·V·(1 − F_c)·(n·l) dω,  B = ∫ D·V·F_c·(n·l) dω,  F_c = (1 − v·h)⁵,
// D the GGX distribution with α = roughness² (perceptual roughness squared) and V the height-correlated
// Smith visibility (Heitz 2014): V = 0.5 / (n·l √((n·v)²(1−α²)+α²) + n·v √((n·l)²(1−α²)+α²)).
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace kiln::probes {

struct DfgLut {
  int width = 0, height = 0;
  std::vector<glm::vec2> texels;  // (A, B); column i ↦ n·v = (i + 0.5)/width, row j (top first) ↦
                                  // perceptual roughness (j + 0.5)/height
  const glm::vec2& at(int i, int j) const { return texels[std::size_t(j) * width + i]; }
};

// Samples per entry that keep every entry within 0.005 of the converged integral: at grazing n·v the
// importance-sampled estimator converges slowly (1024 samples are 0.014 off at n·v = 0.1).
inline constexpr int kDefaultDfgSamples = 16384;

// One entry by GGX importance sampling over a Hammersley set of `samples` points.
glm::dvec2 dfg_entry(double n_dot_v, double roughness, int samples = kDefaultDfgSamples);

// The whole table (rows in parallel with TBB); the default is 128 × 128 (docs/formats.md).
DfgLut compute_dfg(int width = 128, int height = 128, int samples = kDefaultDfgSamples);

}  // namespace kiln::probes
