// The bake of a test scene, failing the calling test when the bake fails.
#pragma once

#include <gtest/gtest.h>

#include "bake_scenes.h"

namespace kiln::bake::test {

inline Baked baked_ok(const scene::Scene& s, float texels_per_metre, const BakeOptions& options) {
  Baked b = bake_scene(s, texels_per_metre, options);
  EXPECT_TRUE(b.error.empty()) << b.error;
  return b;
}

}  // namespace kiln::bake::test
