// The atlas debug picture: every page, each chart's triangles filled in their own colour over a
// checkerboard of the texel grid, so padding, rotation and waste are visible at a glance.
#include <algorithm>
#include <cmath>

#include "kiln/atlas/atlas.h"

namespace kiln::atlas {

namespace {

glm::u8vec3 chart_colour(std::size_t c) {
  // A hash spread over hue; saturated, bright colours that read against the dark grid.
  std::uint32_t h = std::uint32_t(c) * 2654435761u;
  double hue = (h % 3600) / 3600.0 * 6.0;
  double f = hue - std::floor(hue);
  double v = 0.95, s = 0.55 + 0.4 * ((h >> 12) % 100) / 100.0;
  double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r, g, b;
  switch (int(hue) % 6) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  return glm::u8vec3(std::uint8_t(r * 255), std::uint8_t(g * 255), std::uint8_t(b * 255));
}

}  // namespace

DebugImage render_debug_image(const Atlas& atlas, int scale) {
  DebugImage img;
  scale = std::max(1, scale);
  const int gap = 4;
  img.width = atlas.width * scale;
  img.height = atlas.pages * atlas.height * scale + std::max(0, atlas.pages - 1) * gap;
  img.rgb.assign(std::size_t(img.width) * img.height * 3, 0);
  auto put = [&](int x, int y, glm::u8vec3 c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::size_t i = (std::size_t(y) * img.width + x) * 3;
    img.rgb[i] = c.r, img.rgb[i + 1] = c.g, img.rgb[i + 2] = c.b;
  };
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      int page_y = y % (atlas.height * scale + gap);
      bool separator = page_y >= atlas.height * scale;
      bool odd = ((x / scale) + (page_y / scale)) % 2 != 0;
      put(x, y, separator ? glm::u8vec3(128) : odd ? glm::u8vec3(40) : glm::u8vec3(28));
    }
  // Fill every triangle, sampling pixel centres.
  for (const MeshAtlas& mesh : atlas.meshes) {
    for (std::size_t t = 0; t < mesh.chart.size(); ++t) {
      if (mesh.chart[t] == 0xffffffffu) continue;
      const Chart& chart = atlas.charts[mesh.chart[t]];
      const int oy = chart.page * (atlas.height * scale + gap);
      glm::dvec2 p[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = glm::dvec2(mesh.uv[mesh.indices[3 * t + k]]) * glm::dvec2(img.width, atlas.height * scale);
      }
      const glm::u8vec3 colour = chart_colour(mesh.chart[t]);
      int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
      int x1 = std::min(img.width - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
      int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
      int y1 = std::min(atlas.height * scale - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          glm::dvec2 c(x + 0.5, y + 0.5);
          auto edge = [&](const glm::dvec2& a, const glm::dvec2& b) {
            return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
          };
          double e0 = edge(p[0], p[1]), e1 = edge(p[1], p[2]), e2 = edge(p[2], p[0]);
          if ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0)) put(x, oy + y, colour);
        }
    }
  }
  return img;
}

}  // namespace kiln::atlas
