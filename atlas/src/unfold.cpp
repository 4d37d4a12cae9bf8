// Stage 3: unfolding. Orthographic projection onto the chart's mean plane is tried first and kept when it
// is near-isometric (area-weighted L2 stretch ≤ max_projection_stretch, as xatlas keeps projections);
// otherwise LSCM (lscm.cpp). Each result is verified — no flipped triangle, no crossing border edges
// (with no flips, a border that does not cross itself means no overlap), L2 stretch ≤ max_chart_stretch —
// and a chart that fails is cut in two across its principal axis and each connected piece unfolded again.
// A single triangle always unfolds exactly, so the recursion ends.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

struct Local {
  std::vector<std::uint32_t> vertices;   // welded ids
  std::vector<std::array<int, 3>> tris;  // local vertex indices, per face of the piece
  std::vector<glm::dvec3> positions;
};

// The piece's vertices in order of first use. Most charts are a few triangles: their vertices are found
// by a walk over the list, those of larger ones through a hash map.
Local make_local(const WeldedMesh& m, const std::vector<std::uint32_t>& faces) {
  Local l;
  l.tris.reserve(faces.size());
  const bool small = faces.size() <= 16;
  std::unordered_map<std::uint32_t, int> index;
  for (std::uint32_t f : faces) {
    std::array<int, 3> t{};
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = m.tris[f][c];
      int i = -1;
      if (small) {
        const auto it = std::find(l.vertices.begin(), l.vertices.end(), v);
        if (it != l.vertices.end()) i = int(it - l.vertices.begin());
      } else if (const auto it = index.find(v); it != index.end()) {
        i = it->second;
      }
      if (i < 0) {
        i = int(l.vertices.size());
        if (!small) index.emplace(v, i);
        l.vertices.push_back(v);
        l.positions.push_back(m.positions[v]);
      }
      t[c] = i;
    }
    l.tris.push_back(t);
  }
  return l;
}

double signed_area(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
}

// Area-weighted L2 stretch of `uv` after scaling it to the same total area as the surface.
double l2_stretch(const Local& l, const std::vector<glm::dvec2>& uv) {
  double area3 = 0.0, area2 = 0.0;
  for (const auto& t : l.tris) {
    area3 +=
        0.5 * glm::length(glm::cross(l.positions[t[1]] - l.positions[t[0]], l.positions[t[2]] - l.positions[t[0]]));
    area2 += std::abs(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]));
  }
  if (!(area2 > 0.0) || !(area3 > 0.0)) return std::numeric_limits<double>::infinity();
  const double s = std::sqrt(area3 / area2);  // uv × s preserves total area
  double sum = 0.0;
  for (const auto& t : l.tris) {
    glm::dvec2 p1 = uv[t[0]] * s, p2 = uv[t[1]] * s, p3 = uv[t[2]] * s;
    const glm::dvec3 &q1 = l.positions[t[0]], &q2 = l.positions[t[1]], &q3 = l.positions[t[2]];
    double a = signed_area(p1, p2, p3);
    double a3 = 0.5 * glm::length(glm::cross(q2 - q1, q3 - q1));
    if (!(std::abs(a) > 0.0)) return std::numeric_limits<double>::infinity();
    glm::dvec3 ss = (q1 * (p2.y - p3.y) + q2 * (p3.y - p1.y) + q3 * (p1.y - p2.y)) / (2.0 * a);
    glm::dvec3 st = (q1 * (p3.x - p2.x) + q2 * (p1.x - p3.x) + q3 * (p2.x - p1.x)) / (2.0 * a);
    sum += a3 * 0.5 * (glm::dot(ss, ss) + glm::dot(st, st));
  }
  return std::sqrt(sum / area3);
}

bool proper_crossing(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, const glm::dvec2& d) {
  auto orient = [](const glm::dvec2& p, const glm::dvec2& q, const glm::dvec2& r) {
    return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
  };
  double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// True when no two border edges (edges of one face only) cross, found through a uniform grid.
bool border_is_simple(const Local& l, const std::vector<glm::dvec2>& uv) {
  // The edges used once, in order.
  std::vector<std::pair<int, int>> edges, border;
  edges.reserve(3 * l.tris.size());
  for (const auto& t : l.tris)
    for (int e = 0; e < 3; ++e) edges.push_back(std::minmax(t[e], t[(e + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j == i + 1) border.push_back(edges[i]);
    i = j;
  }
  if (border.size() < 4) return true;
  auto crossing = [&](const std::pair<int, int>& e, const std::pair<int, int>& f) {
    if (e.first == f.first || e.first == f.second || e.second == f.first || e.second == f.second) return false;
    return proper_crossing(uv[e.first], uv[e.second], uv[f.first], uv[f.second]);
  };
  if (border.size() <= 16) {  // a few triangles: every pair
    for (std::size_t i = 1; i < border.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (crossing(border[i], border[j])) return false;
    return true;
  }
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& p : uv) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const int cells = std::max(1, int(std::sqrt(double(border.size()))));
  glm::dvec2 size = glm::max((hi - lo) / double(cells), glm::dvec2(1e-300));
  std::vector<std::vector<int>> grid(std::size_t(cells) * cells);
  auto cell_range = [&](const std::pair<int, int>& e, int& x0, int& x1, int& y0, int& y1) {
    glm::dvec2 a = glm::min(uv[e.first], uv[e.second]), b = glm::max(uv[e.first], uv[e.second]);
    x0 = std::clamp(int((a.x - lo.x) / size.x), 0, cells - 1),
    x1 = std::clamp(int((b.x - lo.x) / size.x), 0, cells - 1);
    y0 = std::clamp(int((a.y - lo.y) / size.y), 0, cells - 1),
    y1 = std::clamp(int((b.y - lo.y) / size.y), 0, cells - 1);
  };
  for (int i = 0; i < int(border.size()); ++i) {
    int x0, x1, y0, y1;
    cell_range(border[i], x0, x1, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        for (int j : grid[std::size_t(y) * cells + x])
          if (crossing(border[i], border[j])) return false;
        grid[std::size_t(y) * cells + x].push_back(i);
      }
  }
  return true;
}

bool no_flips(const Local& l, const std::vector<glm::dvec2>& uv) {
  for (const auto& t : l.tris)
    if (!(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]) > 0.0)) return false;
  return true;
}

bool verified(const Local& l, const std::vector<glm::dvec2>& uv, double max_stretch) {
  return no_flips(l, uv) && l2_stretch(l, uv) <= max_stretch && border_is_simple(l, uv);
}

glm::dvec3 mean_normal(const WeldedMesh& m, const std::vector<std::uint32_t>& faces) {
  glm::dvec3 n(0.0);
  for (std::uint32_t f : faces) n += m.normal[f] * m.area[f];
  double len = glm::length(n);
  return len > 1e-300 ? n / len : m.normal[faces.front()];
}

std::vector<glm::dvec2> project(const Local& l, const glm::dvec3& n) {
  // An orthonormal basis (t, b, n) with t × b = n, so counter-clockwise faces stay counter-clockwise.
  glm::dvec3 axis = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  glm::dvec3 t = glm::normalize(glm::cross(axis, n));
  glm::dvec3 b = glm::cross(n, t);
  std::vector<glm::dvec2> uv(l.positions.size());
  for (std::size_t i = 0; i < uv.size(); ++i)
    uv[i] = glm::dvec2(glm::dot(l.positions[i], t), glm::dot(l.positions[i], b));
  return uv;
}

// Splits faces in two across the principal axis of their centroids, then into connected pieces.
std::vector<std::vector<std::uint32_t>> split(const WeldedMesh& m, const std::vector<std::uint32_t>& faces) {
  std::vector<glm::dvec3> c(faces.size());
  glm::dvec3 mean(0.0);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const auto& t = m.tris[faces[i]];
    c[i] = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
    mean += c[i];
  }
  mean /= double(faces.size());
  glm::dmat3 cov(0.0);
  for (const auto& p : c) cov += glm::outerProduct(p - mean, p - mean);
  glm::dvec3 axis(1.0, 0.7, 0.3);
  for (int i = 0; i < 32; ++i) {  // power iteration: the direction of largest spread
    glm::dvec3 next = cov * axis;
    double len = glm::length(next);
    if (!(len > 1e-300)) break;
    axis = next / len;
  }
  std::vector<std::size_t> order(faces.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return glm::dot(c[a], axis) < glm::dot(c[b], axis); });
  std::unordered_map<std::uint32_t, int> side;
  for (std::size_t k = 0; k < order.size(); ++k) side[faces[order[k]]] = k < order.size() / 2 ? 0 : 1;

  std::vector<std::vector<std::uint32_t>> pieces;
  std::unordered_map<std::uint32_t, char> seen;
  for (std::uint32_t start : faces) {
    if (seen[start]) continue;
    std::vector<std::uint32_t> piece;
    seen[start] = 1;
    flood(m, start, piece, [&](std::uint32_t f, std::uint32_t g) {
      const auto it = side.find(g);
      if (it == side.end() || it->second != side[f] || seen[g]) return false;
      seen[g] = 1;
      return true;
    });
    std::sort(piece.begin(), piece.end());
    pieces.push_back(std::move(piece));
  }
  return pieces;
}

}  // namespace

void unfold_chart(const WeldedMesh& m, int mesh_index, std::vector<std::uint32_t> faces, const AtlasOptions& options,
                  std::vector<UnfoldedChart>& out, std::size_t& splits) {
  std::vector<std::vector<std::uint32_t>> work;
  work.push_back(std::move(faces));
  while (!work.empty()) {
    std::vector<std::uint32_t> piece = std::move(work.back());
    work.pop_back();
    Local l = make_local(m, piece);
    UnfoldedChart chart;
    chart.mesh = mesh_index;
    for (std::uint32_t f : piece) chart.area += m.area[f];

    std::vector<glm::dvec2> uv;
    bool ok = false;
    if (piece.size() == 1) {
      uv = project(l, m.normal[piece[0]]);  // exact for one triangle
      ok = true;
      chart.projected = true;
    } else {
      uv = project(l, mean_normal(m, piece));
      if (verified(l, uv, options.max_projection_stretch)) {
        ok = true;
        chart.projected = true;
      } else if (lscm(l.positions, l.tris, uv)) {
        // LSCM's orientation is arbitrary: mirror it if most of the area came out clockwise.
        double signed_sum = 0.0;
        for (const auto& t : l.tris) signed_sum += signed_area(uv[t[0]], uv[t[1]], uv[t[2]]);
        if (signed_sum < 0.0)
          for (auto& p : uv) p.x = -p.x;
        ok = verified(l, uv, options.max_chart_stretch);
      }
    }
    if (!ok) {
      ++splits;
      auto pieces = split(m, piece);
      for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) work.push_back(std::move(*it));
      continue;
    }
    // Scale to metres of surface: the unfolding keeps the chart's total area.
    double area2 = 0.0;
    for (const auto& t : l.tris) area2 += std::abs(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]));
    double s = area2 > 0.0 ? std::sqrt(chart.area / area2) : 1.0;
    for (auto& p : uv) p *= s;
    chart.faces = std::move(piece);
    chart.vertices = std::move(l.vertices);
    chart.corners = std::move(l.tris);
    chart.uv = std::move(uv);
    out.push_back(std::move(chart));
  }
}

// Unfolds every chart of one segmentation (in parallel; collected in a fixed order so the output does
// not depend on the thread count) and turns each to its minimal-area rectangle.
ChartSet unfold_charts(const std::vector<WeldedMesh>& welded, const Segmentation& segmentation,
                       std::span<const MeshInput> meshes, const AtlasOptions& options) {
  struct Task {
    int mesh;
    std::vector<std::uint32_t> faces;
  };
  std::vector<Task> tasks;
  for (std::size_t m = 0; m < welded.size(); ++m) {
    std::vector<std::vector<std::uint32_t>> faces(segmentation.charts[m]);
    const auto& chart_of = segmentation.chart_of[m];
    for (std::uint32_t t = 0; t < chart_of.size(); ++t)
      if (chart_of[t] != kNone) faces[chart_of[t]].push_back(t);
    for (auto& f : faces) tasks.push_back({int(m), std::move(f)});
  }
  std::vector<std::vector<UnfoldedChart>> unfolded(tasks.size());
  std::vector<std::size_t> splits(tasks.size(), 0);
  tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t i) {
    unfold_chart(welded[tasks[i].mesh], tasks[i].mesh, std::move(tasks[i].faces), options, unfolded[i], splits[i]);
  });
  ChartSet set;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    set.splits += splits[i];
    for (auto& c : unfolded[i]) set.charts.push_back(std::move(c));
  }
  const std::size_t n = set.charts.size();
  set.angle.resize(n);
  set.extent.resize(n);
  set.scale.resize(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t c) {
    set.angle[c] = min_area_rect_angle(set.charts[c].uv);
    const double co = std::cos(set.angle[c]), si = std::sin(set.angle[c]);
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& p : set.charts[c].uv) {
      glm::dvec2 q(co * p.x - si * p.y, si * p.x + co * p.y);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
    set.extent[c] = hi - lo;
    set.scale[c] = double(meshes[std::size_t(set.charts[c].mesh)].texel_scale);
  });
  return set;
}

}  // namespace kiln::atlas::detail
