// Stage 2: texel rasterization (raster.h).
#include "raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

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

// Every triangle of the page's meshes clipped to the texel squares it overlaps, sorted by texel (then
// mesh and triangle, which makes the order unique, so a parallel sort gives the same order every run).
std::vector<Fragment> page_fragments(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                                     std::span<const std::size_t> instance_of_mesh, int p) {
  const double W = atlas.width, H = atlas.height;
  std::vector<std::vector<Fragment>> per_mesh(atlas.meshes.size());
  tbb::parallel_for(std::size_t(0), atlas.meshes.size(), [&](std::size_t m) {
    const auto& mesh = atlas.meshes[m];
    if (mesh.page != p) return;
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
      const glm::dvec2 lo = glm::min(tri.v[0], glm::min(tri.v[1], tri.v[2]));
      const glm::dvec2 hi = glm::max(tri.v[0], glm::max(tri.v[1], tri.v[2]));
      const int x0 = std::max(0, int(std::floor(lo.x))), x1 = std::min(atlas.width - 1, int(std::floor(hi.x)));
      const int y0 = std::max(0, int(std::floor(lo.y))), y1 = std::min(atlas.height - 1, int(std::floor(hi.y)));
      for (int y = y0; y <= y1; ++y) {
        const Polygon row = clip(clip(tri, 1, y, 1.0), 1, y + 1.0, -1.0);
        if (row.n < 3) continue;
        for (int x = x0; x <= x1; ++x) {
          const Polygon piece = clip(clip(row, 0, x, 1.0), 0, x + 1.0, -1.0);
          if (piece.n < 3 || std::fabs(signed_area(piece)) < 1e-9) continue;
          per_mesh[m].push_back(
              {std::uint32_t(y * atlas.width + x), std::uint32_t(m), std::uint32_t(t), piece, orientation});
        }
      }
    }
  });
  std::vector<Fragment> fragments;
  for (auto& f : per_mesh) fragments.insert(fragments.end(), f.begin(), f.end());
  tbb::parallel_sort(fragments.begin(), fragments.end(), [](const Fragment& a, const Fragment& b) {
    return std::tie(a.texel, a.mesh, a.triangle) < std::tie(b.texel, b.mesh, b.triangle);
  });
  return fragments;
}

// The texel's K sample positions in texel space, the one nearest its centre first.
std::array<glm::dvec2, 64> texel_samples_at(std::uint32_t texel, int width, int p, int K, std::uint32_t seed) {
  const int tx = int(texel % std::uint32_t(width)), ty = int(texel / std::uint32_t(width));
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
  return samples;
}

// The surface point for sample q of a texel whose pieces are `pieces`: in the piece that holds q, or at the
// nearest point of the nearest piece.
SurfacePoint place_point(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                         std::span<const std::size_t> instance_of_mesh, std::span<const Fragment> pieces,
                         glm::dvec2 q) {
  double best_d2 = std::numeric_limits<double>::infinity();
  glm::dvec2 best_q = q;
  std::size_t best = 0;
  for (std::size_t f = 0; f < pieces.size() && best_d2 > 0; ++f) {
    double d2;
    const glm::dvec2 c = closest_in_polygon(pieces[f].piece, pieces[f].orientation, q, d2);
    if (d2 < best_d2) {
      best_d2 = d2;
      best_q = c;
      best = f;
    }
  }
  const Fragment& frag = pieces[best];
  const auto& mesh = atlas.meshes[frag.mesh];
  const glm::dvec2 size(atlas.width, atlas.height);
  const glm::dvec2 a = glm::dvec2(mesh.uv[mesh.indices[3 * frag.triangle]]) * size,
                   b = glm::dvec2(mesh.uv[mesh.indices[3 * frag.triangle + 1]]) * size,
                   c = glm::dvec2(mesh.uv[mesh.indices[3 * frag.triangle + 2]]) * size;
  // The point may lie on the triangle's border — snapped there, or a texel centre on a chart edge — where
  // another face may meet this one: step a fiftieth of a texel towards the triangle's centroid (inside it,
  // as it is convex), so that the point lies strictly inside the surface and its rays cannot slip past the
  // face beside it.
  const glm::dvec2 to = (a + b + c) / 3.0 - best_q;
  const double len = glm::length(to);
  if (len > 0) best_q += to * std::min(1.0, 0.02 / len);
  const double d = cross2(b - a, c - a);
  double b1 = cross2(best_q - a, c - a) / d, b2 = cross2(b - a, best_q - a) / d;
  b1 = std::clamp(b1, 0.0, 1.0);
  b2 = std::clamp(b2, 0.0, 1.0 - b1);
  return surfaces.point(std::uint32_t(instance_of_mesh[frag.mesh]), frag.triangle, float(b1), float(b2));
}

}  // namespace

std::vector<PageTexels> rasterize_pages(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                                        std::span<const std::size_t> instance_of_mesh, int texel_samples,
                                        std::uint32_t seed) {
  std::vector<PageTexels> pages(std::max(atlas.pages, 0));
  const int K = std::clamp(texel_samples, 1, 64);
  for (int p = 0; p < atlas.pages; ++p) {
    PageTexels& page = pages[p];
    page.width = atlas.width;
    page.height = atlas.height;
    const std::vector<Fragment> fragments = page_fragments(surfaces, atlas, instance_of_mesh, p);
    std::vector<std::size_t> group;  // covered texel k's fragments are [group[k], group[k + 1])
    for (std::size_t f = 0; f < fragments.size(); ++f)
      if (f == 0 || fragments[f].texel != fragments[f - 1].texel) group.push_back(f);
    group.push_back(fragments.size());
    const std::size_t texels = group.size() - 1;
    page.texel.resize(texels);
    page.chart.resize(texels);
    page.first.resize(texels + 1);
    page.points.resize(texels * std::size_t(K));
    tbb::parallel_for(std::size_t(0), texels, [&](std::size_t k) {
      const Fragment& f = fragments[group[k]];
      page.texel[k] = f.texel;
      page.chart[k] = std::int32_t(atlas.meshes[f.mesh].chart[f.triangle]);
      page.first[k] = std::uint32_t(k * std::size_t(K));
      const std::span<const Fragment> pieces(fragments.data() + group[k], group[k + 1] - group[k]);
      const auto samples = texel_samples_at(f.texel, atlas.width, p, K, seed);
      for (int s = 0; s < K; ++s)
        page.points[k * std::size_t(K) + std::size_t(s)] =
            place_point(surfaces, atlas, instance_of_mesh, pieces, samples[s]);
    });
    page.first[texels] = std::uint32_t(page.points.size());
  }
  return pages;
}

}  // namespace kiln::bake::detail
