// The bake of a test scene, failing the calling test when the bake fails.
#pragma once

#include <cmath>

#include <gtest/gtest.h>

#include "bake_scenes.h"

namespace kiln::bake::test {

inline Baked baked_ok(const scene::Scene& s, float texels_per_metre, const BakeOptions& options) {
  Baked b = bake_scene(s, texels_per_metre, options);
  EXPECT_TRUE(b.error.empty()) << b.error;
  return b;
}

// The per-texel noise (standard deviation) of a bake, from two bakes that differ only in their seed:
// var(a − b) = 2σ² (the texel points do not depend on the seed).
inline double noise_sigma(const Baked& a, const Baked& b, int channel = 1) {
  double sum2 = 0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < a.maps.pages.size() && p < b.maps.pages.size(); ++p)
    for (std::size_t i = 0; i < a.maps.pages[p].state.size(); ++i) {
      if (a.maps.pages[p].state[i] != TexelState::valid) continue;
      const double d = a.maps.pages[p].irradiance[i][channel] - b.maps.pages[p].irradiance[i][channel];
      sum2 += d * d;
      ++n;
    }
  return n ? std::sqrt(sum2 / (2.0 * n)) : 0.0;
}

}  // namespace kiln::bake::test
