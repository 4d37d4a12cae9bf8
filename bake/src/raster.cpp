// Stage 2: texel rasterization (raster.h).
#include "raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "kiln/core/sampling.h"

namespace kiln::bake::detail {

namespace {

// A convex polygon in texel space: a triangle clipped to a texel square has at most 7 vertices.
struct Polygon {
  std::array<glm::dvec2, 8> v;
  int n = 0;
};

// Sutherland–Hodgman against one half-plane  sign · (p[axis] − bound) ≥ 0.
Polygon clip(const Polygon& in, int axis, double bound, double sign) {
  Polygon out;
  for (int i = 0; i < in.n; ++i) {
    const glm::dvec2 a = in.v[i], b = in.v[(i + 1) % in.n];
    const double da = sign * (a[axis] - bound), db = sign * (b[axis] - bound);
    if (da >= 0) out.v[out.n++] = a;
    if ((da >= 0) != (db >= 0)) out.v[out.n++] = a + (b - a) * (da / (da - db));
    if (out.n >= 7) break;
  }
  return out;
}

double signed_area(const Polygon& p) {
  double a = 0;
  for (int i = 0; i < p.n; ++i) {
    const glm::dvec2 u = p.v[i], w = p.v[(i + 1) % p.n];
    a += u.x * w.y - w.x * u.y;
  }
  return 0.5 * a;
}

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

glm::dvec2 closest_on_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// The nearest point of the convex polygon to p (p itself when inside), and its squared distance.
glm::dvec2 closest_in_polygon(const Polygon& poly, double orientation, glm::dvec2 p, double& dist2) {
  bool inside = true;
  for (int i = 0; i < poly.n && inside; ++i)
    inside = orientation * cross2(poly.v[(i + 1) % poly.n] - poly.v[i], p - poly.v[i]) >= 0;
  if (inside) {
    dist2 = 0;
    return p;
  }
  dist2 = std::numeric_limits<double>::infinity();
  glm::dvec2 best = p;
  for (int i = 0; i < poly.n; ++i) {
    const glm::dvec2 c = closest_on_segment(p, poly.v[i], poly.v[(i + 1) % poly.n]);
    const double d2 = glm::dot(c - p, c - p);
    if (d2 < dist2) {
      dist2 = d2;
      best = c;
    }
  }
  return best;
}

struct Fragment {
  std::uint32_t texel;
  std::uint32_t mesh;
  std::uint32_t triangle;
  Polygon piece;
  double orientation;  // +1 or −1: the winding of the triangle in texel space
};

}  // namespace

std::vector<PageTexels> rasterize_pages(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                                        std::span<const std::size_t> instance_of_mesh, int texel_samples,
                                        std::uint32_t seed) {
  std::vector<PageTexels> pages(std::max(atlas.pages, 0));
  for (int p = 0; p < atlas.pages; ++p) {
    PageTexels& page = pages[p];
    page.width = atlas.width;
    page.height = atlas.height;
    const double W = atlas.width, H = atlas.height;

    std::vector<Fragment> fragments;
    for (std::size_t m = 0; m < atlas.meshes.size(); ++m) {
      const auto& mesh = atlas.meshes[m];
      if (mesh.page != p) continue;
      const auto instance = std::uint32_t(instance_of_mesh[m]);
      for (std::size_t t = 0; 3 * t + 2 < mesh.indices.size(); ++t) {
        if (surfaces.area(instance, std::uint32_t(t)) <= 0.0f) continue;  // zero-area: a UV, no texels
        Polygon tri;
        tri.n = 3;
        for (int k = 0; k < 3; ++k) {
          const glm::vec2 uv = mesh.uv[mesh.indices[3 * t + k]];
          tri.v[k] = {uv.x * W, uv.y * H};
        }
        const double area = signed_area(tri);
        if (!(std::fabs(area) > 1e-12)) continue;
        const double orientation = area > 0 ? 1.0 : -1.0;
        glm::dvec2 lo = glm::min(tri.v[0], glm::min(tri.v[1], tri.v[2]));
        glm::dvec2 hi = glm::max(tri.v[0], glm::max(tri.v[1], tri.v[2]));
        const int x0 = std::max(0, int(std::floor(lo.x))), x1 = std::min(atlas.width - 1, int(std::floor(hi.x)));
        const int y0 = std::max(0, int(std::floor(lo.y))), y1 = std::min(atlas.height - 1, int(std::floor(hi.y)));
        for (int y = y0; y <= y1; ++y) {
          const Polygon row = clip(clip(tri, 1, y, 1.0), 1, y + 1.0, -1.0);
          if (row.n < 3) continue;
          for (int x = x0; x <= x1; ++x) {
            Polygon piece = clip(clip(row, 0, x, 1.0), 0, x + 1.0, -1.0);
            if (piece.n < 3 || std::fabs(signed_area(piece)) < 1e-9) continue;
            fragments.push_back(
                {std::uint32_t(y * atlas.width + x), std::uint32_t(m), std::uint32_t(t), piece, orientation});
          }
        }
      }
    }
    std::stable_sort(fragments.begin(), fragments.end(),
                     [](const Fragment& a, const Fragment& b) { return a.texel < b.texel; });

    const int K = std::max(1, texel_samples);
    for (std::size_t begin = 0; begin < fragments.size();) {
      std::size_t end = begin;
      while (end < fragments.size() && fragments[end].texel == fragments[begin].texel) ++end;
      const std::uint32_t texel = fragments[begin].texel;
      const int tx = int(texel % atlas.width), ty = int(texel / atlas.width);
      page.texel.push_back(texel);
      page.chart.push_back(std::int32_t(atlas.meshes[fragments[begin].mesh].chart[fragments[begin].triangle]));
      page.first.push_back(std::uint32_t(page.points.size()));
      const sampling::Sampler2D stratified(seed, texel ^ (std::uint32_t(p) << 28), 0);
      std::array<glm::dvec2, 64> samples;
      for (int k = 0; k < K; ++k) {
        samples[k] = {tx + 0.5, ty + 0.5};
        if (K > 1) {
          const auto s = stratified(std::uint32_t(k));
          samples[k] = {tx + s.x, ty + s.y};
        }
      }
      const glm::dvec2 centre = {tx + 0.5, ty + 0.5};
      int central = 0;
      for (int k = 1; k < K; ++k)
        if (glm::dot(samples[k] - centre, samples[k] - centre) <
            glm::dot(samples[central] - centre, samples[central] - centre))
          central = k;
      std::swap(samples[0], samples[central]);
      for (int k = 0; k < K; ++k) {
        const glm::dvec2 q = samples[k];
        // The piece that holds q, or the one nearest to it.
        double best_d2 = std::numeric_limits<double>::infinity();
        glm::dvec2 best_q = q;
        std::size_t best = begin;
        for (std::size_t f = begin; f < end && best_d2 > 0; ++f) {
          double d2;
          const glm::dvec2 c = closest_in_polygon(fragments[f].piece, fragments[f].orientation, q, d2);
          if (d2 < best_d2) {
            best_d2 = d2;
            best_q = c;
            best = f;
          }
        }
        const Fragment& frag = fragments[best];
        const auto& mesh = atlas.meshes[frag.mesh];
        glm::dvec2 a, b, c;
        {
          const glm::vec2 ua = mesh.uv[mesh.indices[3 * frag.triangle]],
                          ub = mesh.uv[mesh.indices[3 * frag.triangle + 1]],
                          uc = mesh.uv[mesh.indices[3 * frag.triangle + 2]];
          a = {ua.x * W, ua.y * H};
          b = {ub.x * W, ub.y * H};
          c = {uc.x * W, uc.y * H};
        }
        {
          // The point may lie on the triangle's border — snapped there, or a texel centre on a chart edge —
          // where another face may meet this one: step a fiftieth of a texel towards the triangle's centroid
          // (inside it, as it is convex), so that the point lies strictly inside the surface and its rays
          // cannot slip past the face beside it.
          const glm::dvec2 centroid = (a + b + c) / 3.0;
          const glm::dvec2 to = centroid - best_q;
          const double len = glm::length(to);
          if (len > 0) best_q += to * std::min(1.0, 0.02 / len);
        }
        const double d = cross2(b - a, c - a);
        double b1 = cross2(best_q - a, c - a) / d, b2 = cross2(b - a, best_q - a) / d;
        b1 = std::clamp(b1, 0.0, 1.0);
        b2 = std::clamp(b2, 0.0, 1.0 - b1);
        page.points.push_back(
            surfaces.point(std::uint32_t(instance_of_mesh[frag.mesh]), frag.triangle, float(b1), float(b2)));
      }
      begin = end;
    }
    page.first.push_back(std::uint32_t(page.points.size()));
  }
  return pages;
}

}  // namespace kiln::bake::detail
