// An independent check of an atlas: every chart's conservative texel footprint, found by clipping each
// triangle against each texel square (Sutherland–Hodgman) rather than the packer's separating-axis test,
// then overlaps (a texel in two charts) and padding (texels of two charts closer than `padding`).
#pragma once

#include <algorithm>
#include <map>
#include <vector>

#include "kiln/atlas/atlas.h"

namespace kiln::atlas::test {

inline double clipped_area(std::vector<glm::dvec2> poly, double x0, double y0, double x1, double y1) {
  auto clip = [&](auto inside, auto cut) {
    std::vector<glm::dvec2> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      glm::dvec2 a = poly[i], b = poly[(i + 1) % poly.size()];
      bool ia = inside(a), ib = inside(b);
      if (ia) out.push_back(a);
      if (ia != ib) out.push_back(cut(a, b));
    }
    poly = std::move(out);
  };
  auto lerp_x = [](double x) {
    return [x](glm::dvec2 a, glm::dvec2 b) {
      double t = (x - a.x) / (b.x - a.x);
      return glm::dvec2(x, a.y + t * (b.y - a.y));
    };
  };
  auto lerp_y = [](double y) {
    return [y](glm::dvec2 a, glm::dvec2 b) {
      double t = (y - a.y) / (b.y - a.y);
      return glm::dvec2(a.x + t * (b.x - a.x), y);
    };
  };
  clip([&](glm::dvec2 p) { return p.x >= x0; }, lerp_x(x0));
  if (poly.empty()) return 0.0;
  clip([&](glm::dvec2 p) { return p.x <= x1; }, lerp_x(x1));
  if (poly.empty()) return 0.0;
  clip([&](glm::dvec2 p) { return p.y >= y0; }, lerp_y(y0));
  if (poly.empty()) return 0.0;
  clip([&](glm::dvec2 p) { return p.y <= y1; }, lerp_y(y1));
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto &p = poly[i], &q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * std::abs(a);
}

struct CheckResult {
  std::size_t overlaps = 0;
  std::size_t padding_violations = 0;
  std::size_t covered_texels = 0;
};

inline CheckResult check_atlas(const Atlas& atlas) {
  CheckResult r;
  const int w = atlas.width, h = atlas.height;
  for (int page = 0; page < atlas.pages; ++page) {
    std::vector<std::int64_t> owner(std::size_t(w) * h, -1);
    for (const MeshAtlas& mesh : atlas.meshes) {
      if (mesh.page != page) continue;
      for (std::size_t t = 0; t < mesh.chart.size(); ++t) {
        if (mesh.chart[t] == 0xffffffffu) continue;
        std::vector<glm::dvec2> tri(3);
        for (int k = 0; k < 3; ++k) tri[k] = glm::dvec2(mesh.uv[mesh.indices[3 * t + k]]) * glm::dvec2(w, h);
        double a = 0.5 * std::abs((tri[1].x - tri[0].x) * (tri[2].y - tri[0].y) -
                                  (tri[2].x - tri[0].x) * (tri[1].y - tri[0].y));
        if (a < 1e-9) continue;  // a sliver below float precision covers nothing
        int x0 = std::max(0, int(std::floor(std::min({tri[0].x, tri[1].x, tri[2].x}))));
        int x1 = std::min(w - 1, int(std::floor(std::max({tri[0].x, tri[1].x, tri[2].x}))));
        int y0 = std::max(0, int(std::floor(std::min({tri[0].y, tri[1].y, tri[2].y}))));
        int y1 = std::min(h - 1, int(std::floor(std::max({tri[0].y, tri[1].y, tri[2].y}))));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            // Any overlap of positive area with the texel square (a relative 1e-12 absorbs rounding).
            if (clipped_area(tri, x, y, x + 1, y + 1) <= 1e-12 * std::max(1.0, a)) continue;
            auto& o = owner[std::size_t(y) * w + x];
            if (o >= 0 && o != std::int64_t(mesh.chart[t])) ++r.overlaps;
            if (o < 0) ++r.covered_texels;
            o = std::int64_t(mesh.chart[t]);
          }
      }
    }
    const int p = atlas.padding;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        auto o = owner[std::size_t(y) * w + x];
        if (o < 0) continue;
        bool bad = false;
        for (int dy = -p; dy <= p && !bad; ++dy)
          for (int dx = -p; dx <= p && !bad; ++dx) {
            int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            auto n = owner[std::size_t(ny) * w + nx];
            bad = n >= 0 && n != o;
          }
        r.padding_violations += bad ? 1 : 0;
      }
  }
  return r;
}

}  // namespace kiln::atlas::test
