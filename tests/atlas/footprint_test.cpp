// White-box test of the chart footprint: the per-row spans that rasterize() fills must be exactly the
// texels that the separating-axis test (the footprint's definition) accepts.
#include <random>

#include <gtest/gtest.h>

#include "internal.h"

namespace kiln::atlas::detail {
namespace {

// Every texel of a 12 × 12 window, both ways, for one triangle.
void expect_same_texels(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  for (int y = -1; y < 12; ++y) {
    int x0 = 0, x1 = -1;
    const bool any = touched_span(a, b, c, y, x0, x1);
    for (int x = -2; x < 13; ++x) {
      const bool by_span = any && x >= x0 && x <= x1;
      ASSERT_EQ(by_span, triangle_touches_texel(a, b, c, x, y))
          << "texel (" << x << ", " << y << ") of triangle (" << a.x << ", " << a.y << ") (" << b.x << ", " << b.y
          << ") (" << c.x << ", " << c.y << ")";
    }
  }
}

TEST(Footprint, RowSpansMatchTheSeparatingAxisTest) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(0.0, 10.0), small(-0.6, 0.6);
  for (int i = 0; i < 3000; ++i) {
    glm::dvec2 a(coord(rng), coord(rng)), b, c;
    switch (i % 4) {
      case 0:  // any triangle
        b = {coord(rng), coord(rng)}, c = {coord(rng), coord(rng)};
        break;
      case 1:  // a sliver smaller than a texel
        b = a + glm::dvec2(small(rng), small(rng)), c = a + glm::dvec2(small(rng), small(rng));
        break;
      case 2:  // corners on texel lines and edges along them
        a = glm::floor(a), b = a + glm::dvec2(std::floor(coord(rng) * 0.4), 0.0), c = a + glm::dvec2(0.0, 3.0);
        break;
      default:  // degenerate: a segment, or a point
        b = i % 8 == 3 ? glm::dvec2(coord(rng), coord(rng)) : a, c = 0.5 * (a + b);
        break;
    }
    expect_same_texels(a, b, c);
  }
}

}  // namespace
}  // namespace kiln::atlas::detail
