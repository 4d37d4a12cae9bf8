// Stage 2: segmentation into charts.
//
// 1. Planar regions first (as xatlas does): faces connected across soft edges whose normals lie within
//    0.5° of the region's first face become one chart when every soft edge around them bends by 45° or
//    more — a wall is one chart with no distortion.
// 2. The rest grows from seeds by a priority queue over the chart border (D-Charts, Sander et al. 2003;
//    xatlas's cost): cost = 1 − n_f·N_chart (normal deviation from the chart's area-weighted normal),
//    minus `shared_edge_bonus` for each further edge the face shares with the chart (compact charts,
//    straight borders). A face beyond `max_cone_degrees` of the chart normal, across a hard edge, or past the
//    area/size caps is refused. Then seeds move to the face nearest each chart's centroid and all charts
//    regrow at once, `relocation_iterations` times (Lloyd-style relocation).
// 3. Teeth on the borders between grown charts move across (smooth_borders).
// 4. Small charts merge into the neighbour they share most of their border with (merge_charts).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>

#include <tbb/parallel_for.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

constexpr double kPlanarCos = 0.99996192306;  // cos(0.5°)
constexpr double kCreaseCos = 0.70710678118;  // cos(45°): a planar region must end at creases this sharp

struct ChartState {
  glm::dvec3 normal_sum{0.0};
  double area = 0.0;
  glm::dvec3 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
  glm::dvec3 normal() const {
    double len = glm::length(normal_sum);
    return len > 0.0 ? normal_sum / len : glm::dvec3(0.0);
  }
};

struct Candidate {
  double cost;
  std::uint32_t face;
  std::uint32_t chart;
  bool operator>(const Candidate& o) const { return std::tie(cost, face, chart) > std::tie(o.cost, o.face, o.chart); }
};

class Grower {
 public:
  Grower(const WeldedMesh& mesh, const AtlasOptions& options, double shared_edge_bonus,
         std::vector<std::uint32_t>& chart_of)
      : m_(mesh),
        chart_of_(chart_of),
        bonus_(shared_edge_bonus),
        cos_cone_(std::cos(double(options.max_cone_degrees) * M_PI / 180.0)),
        max_area_(options.max_chart_area > 0 ? double(options.max_chart_area)
                                             : std::numeric_limits<double>::infinity()),
        max_size_(options.max_chart_size > 0 ? double(options.max_chart_size)
                                             : std::numeric_limits<double>::infinity()) {}

  std::uint32_t new_chart() {
    charts_.emplace_back();
    return std::uint32_t(charts_.size() - 1);
  }

  bool fits_limits(std::uint32_t c, std::uint32_t f) const {
    const ChartState& s = charts_[c];
    if (s.area + m_.area[f] > max_area_) return false;
    glm::dvec3 lo = s.lo, hi = s.hi;
    for (int k = 0; k < 3; ++k)
      lo = glm::min(lo, m_.positions[m_.tris[f][k]]), hi = glm::max(hi, m_.positions[m_.tris[f][k]]);
    glm::dvec3 ext = hi - lo;
    return std::max({ext.x, ext.y, ext.z}) <= max_size_;
  }

  void add(std::uint32_t c, std::uint32_t f) {
    chart_of_[f] = c;
    ChartState& s = charts_[c];
    s.normal_sum += m_.normal[f] * m_.area[f];
    s.area += m_.area[f];
    for (int k = 0; k < 3; ++k) {
      s.lo = glm::min(s.lo, m_.positions[m_.tris[f][k]]);
      s.hi = glm::max(s.hi, m_.positions[m_.tris[f][k]]);
    }
  }

  // Cost of adding f to chart c, or +inf when refused.
  double cost(std::uint32_t c, std::uint32_t f) const {
    glm::dvec3 n = charts_[c].normal();
    double d = glm::dot(m_.normal[f], n);
    if (d < cos_cone_ || !fits_limits(c, f)) return std::numeric_limits<double>::infinity();
    int shared = 0;
    for (int e = 0; e < 3; ++e) {
      std::uint32_t g = m_.neighbour[f][e];
      shared += (g != kNone && chart_of_[g] == c) ? 1 : 0;
    }
    return (1.0 - d) - bonus_ * double(std::max(0, shared - 1));
  }

  void push_neighbours(std::uint32_t c, std::uint32_t f) {
    for (int e = 0; e < 3; ++e) {
      std::uint32_t g = m_.neighbour[f][e];
      if (g == kNone || chart_of_[g] != kNone || m_.degenerate[g]) continue;
      double k = cost(c, g);
      if (std::isfinite(k)) queue_.push({k, g, c});
    }
  }

  // Grows the charts whose seeds were added until no candidate is left.
  void run() {
    while (!queue_.empty()) {
      Candidate top = queue_.top();
      queue_.pop();
      if (chart_of_[top.face] != kNone) continue;
      double now = cost(top.chart, top.face);
      if (!std::isfinite(now)) continue;
      if (now > top.cost + 1e-12) {  // the chart normal moved since this entry was queued
        queue_.push({now, top.face, top.chart});
        continue;
      }
      add(top.chart, top.face);
      push_neighbours(top.chart, top.face);
    }
  }

  void seed(std::uint32_t c, std::uint32_t f) {
    add(c, f);
    push_neighbours(c, f);
  }

  const ChartState& state(std::uint32_t c) const { return charts_[c]; }
  std::size_t chart_count() const { return charts_.size(); }

 private:
  const WeldedMesh& m_;
  std::vector<std::uint32_t>& chart_of_;
  double bonus_;
  std::vector<ChartState> charts_;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue_;
  double cos_cone_, max_area_, max_size_;
};

// A cone of normals: every normal of the chart lies within `angle` of `axis`.
struct Cone {
  glm::dvec3 axis{0.0};
  double angle = 0.0;
};

// The smallest cone holding both (conservative), as in bounding-cone hierarchies.
Cone merge_cones(const Cone& a, const Cone& b) {
  double phi = std::acos(std::clamp(glm::dot(a.axis, b.axis), -1.0, 1.0));
  if (phi + b.angle <= a.angle) return a;
  if (phi + a.angle <= b.angle) return b;
  double angle = 0.5 * (phi + a.angle + b.angle);
  if (angle >= M_PI || phi < 1e-12) return {a.axis, std::max(a.angle, b.angle) + phi};
  // Rotate a's axis towards b's by (angle − a.angle) in their common plane.
  double t = angle - a.angle;
  glm::dvec3 ortho = glm::normalize(b.axis - a.axis * glm::dot(a.axis, b.axis));
  return {glm::normalize(a.axis * std::cos(t) + ortho * std::sin(t)), angle};
}

// Stage 2b: border smoothing. A face of a grown chart that touches its chart along one edge only and
// another grown chart along its other two is a tooth on their common border (region growing leaves them
// where two fronts met): it moves to that neighbour when its normal lies within the neighbour's cone.
// Repeated until nothing moves (ten passes at most). A face with one edge in its chart is a leaf of the
// chart, so no chart comes apart; planar charts (numbers below first_grown) are left as they are, their
// projection being exact only for their own plane.
void smooth_borders(const WeldedMesh& m, const AtlasOptions& options, std::uint32_t first_grown,
                    std::vector<std::uint32_t>& chart_of, std::uint32_t charts) {
  const double cos_cone = std::cos(double(options.max_cone_degrees) * M_PI / 180.0);
  const auto grown = [&](std::uint32_t c) { return c != kNone && c >= first_grown; };
  std::vector<glm::dvec3> normal(charts);
  for (int pass = 0; pass < 10; ++pass) {
    std::fill(normal.begin(), normal.end(), glm::dvec3(0.0));
    for (std::uint32_t t = 0; t < m.tris.size(); ++t)
      if (grown(chart_of[t])) normal[chart_of[t]] += m.normal[t] * m.area[t];
    for (auto& n : normal) {
      const double len = glm::length(n);
      if (len > 0.0) n /= len;
    }
    bool moved = false;
    for (std::uint32_t t = 0; t < m.tris.size(); ++t) {
      const std::uint32_t c = chart_of[t];
      if (!grown(c)) continue;
      std::array<std::uint32_t, 3> across{};
      int own = 0;
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t g = m.neighbour[t][e];
        across[e] = g == kNone ? kNone : chart_of[g];
        own += across[e] == c ? 1 : 0;
      }
      if (own != 1) continue;
      for (std::uint32_t d : across) {
        if (!grown(d) || d == c || std::count(across.begin(), across.end(), d) < 2) continue;
        if (glm::dot(m.normal[t], normal[d]) < cos_cone) continue;
        chart_of[t] = d;
        moved = true;
        break;
      }
    }
    if (!moved) break;
  }
}

// Numbers the charts that faces name 0, 1, … in order of their first face.
void number_by_first_face(std::vector<std::uint32_t>& chart_of, std::uint32_t& charts) {
  std::vector<std::uint32_t> number(charts, kNone);
  std::uint32_t n = 0;
  for (std::uint32_t& c : chart_of) {
    if (c == kNone) continue;
    if (number[c] == kNone) number[c] = n++;
    c = number[c];
  }
  charts = n;
}

// Stage 2c: merge charts into the neighbour they share most of their border with, when at least
// kMergeBorderShare of their perimeter touches it and the merged normals stay within the cone: bevels
// and slivers between large charts stop being charts of their own (xatlas's merge step), which saves the
// padding around each.
constexpr double kMergeBorderShare = 0.4;

void merge_charts(const WeldedMesh& m, const AtlasOptions& options, std::vector<std::uint32_t>& chart_of,
                  std::uint32_t& charts) {
  const double max_cone = double(options.max_cone_degrees) * M_PI / 180.0;
  const double max_area =
      options.max_chart_area > 0 ? double(options.max_chart_area) : std::numeric_limits<double>::infinity();
  std::vector<std::uint32_t> parent(charts);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  std::vector<Cone> cone(charts);
  std::vector<double> area(charts, 0.0), perimeter(charts, 0.0);
  std::vector<char> first(charts, 1);
  auto edge_length = [&](std::uint32_t f, int e) {
    return glm::length(m.positions[m.tris[f][(e + 1) % 3]] - m.positions[m.tris[f][e]]);
  };
  for (std::uint32_t t = 0; t < m.tris.size(); ++t) {
    std::uint32_t c = chart_of[t];
    if (c == kNone) continue;
    area[c] += m.area[t];
    if (first[c]) {
      cone[c] = {m.normal[t], 0.0};
      first[c] = 0;
    } else {
      cone[c] = merge_cones(cone[c], {m.normal[t], 0.0});
    }
    for (int e = 0; e < 3; ++e) {
      std::uint32_t g = m.neighbour[t][e];
      if (g == kNone || chart_of[g] != c) perimeter[c] += edge_length(t, e);
    }
  }
  if (options.max_chart_size > 0) return;  // merging would need extents; keep the caps exact
  for (int pass = 0; pass < 3; ++pass) {
    // Shared border length between each pair of current charts.
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> shared;
    for (std::uint32_t t = 0; t < m.tris.size(); ++t) {
      if (chart_of[t] == kNone) continue;
      std::uint32_t c = find(chart_of[t]);
      for (int e = 0; e < 3; ++e) {
        std::uint32_t g = m.neighbour[t][e];
        if (g == kNone || chart_of[g] == kNone) continue;
        std::uint32_t d = find(chart_of[g]);
        if (d != c) shared[{c, d}] += edge_length(t, e);
      }
    }
    std::vector<std::uint32_t> order;
    for (std::uint32_t c = 0; c < charts; ++c)
      if (find(c) == c) order.push_back(c);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return area[a] < area[b]; });
    bool merged_any = false;
    for (std::uint32_t c : order) {
      if (find(c) != c) continue;
      std::uint32_t best = kNone;
      double best_len = 0.0;
      for (auto it = shared.lower_bound({c, 0}); it != shared.end() && it->first.first == c; ++it) {
        std::uint32_t d = find(it->first.second);
        if (d == c) continue;
        if (it->second > best_len || (it->second == best_len && d < best)) best_len = it->second, best = d;
      }
      if (best == kNone || best_len < kMergeBorderShare * perimeter[c]) continue;
      Cone merged = merge_cones(cone[best], cone[c]);
      if (merged.angle > max_cone || area[best] + area[c] > max_area) continue;
      parent[c] = best;
      cone[best] = merged;
      area[best] += area[c];
      perimeter[best] += perimeter[c] - 2.0 * best_len;
      merged_any = true;
    }
    if (!merged_any) break;
  }
  for (std::uint32_t t = 0; t < m.tris.size(); ++t)
    if (chart_of[t] != kNone) chart_of[t] = find(chart_of[t]);
  number_by_first_face(chart_of, charts);
}

// Step 1: planar regions that end at creases become charts (final_chart, numbered from `charts` on);
// afterwards chart_of marks them taken (kNone − 1) and everything else free.
void planar_charts(const WeldedMesh& m, const AtlasOptions& options, double shared_edge_bonus,
                   std::vector<std::uint32_t>& chart_of, std::vector<std::uint32_t>& final_chart,
                   std::uint32_t& charts) {
  const std::size_t nt = m.tris.size();
  Grower planar(m, options, shared_edge_bonus, chart_of);
  std::vector<std::uint32_t> region;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (chart_of[t] != kNone || m.degenerate[t]) continue;
    std::uint32_t c = planar.new_chart();
    region.clear();
    planar.add(c, t);
    flood(m, t, region, [&](std::uint32_t, std::uint32_t g) {
      if (chart_of[g] != kNone || m.degenerate[g]) return false;
      if (glm::dot(m.normal[g], m.normal[t]) < kPlanarCos || !planar.fits_limits(c, g)) return false;
      planar.add(c, g);
      return true;
    });
    // Keep the region as a chart of its own only where it ends at a crease (as xatlas does): a wall
    // meeting a floor, not a flat quad on a curved surface, which region growing handles better.
    bool creased = region.size() >= 2;
    for (std::size_t i = 0; i < region.size() && creased; ++i) {
      const std::uint32_t f = region[i];
      for (int e = 0; e < 3 && creased; ++e) {
        std::uint32_t g = m.neighbour[f][e];
        if (g != kNone && chart_of[g] != c && glm::dot(m.normal[g], m.normal[t]) > kCreaseCos) creased = false;
      }
    }
    if (creased) {
      for (std::uint32_t f : region) final_chart[f] = charts;
      ++charts;
    } else {
      for (std::uint32_t f : region) chart_of[f] = kNone;
    }
  }
  // Only planar charts stay assigned for the growth below.
  for (std::uint32_t t = 0; t < nt; ++t) chart_of[t] = final_chart[t] != kNone ? kNone - 1 : kNone;
}

// Step 2: region growing over the faces in `order` (what is left, largest first), then seed relocation.
void grow_charts(const WeldedMesh& m, const AtlasOptions& options, double shared_edge_bonus,
                 const std::vector<std::uint32_t>& order, std::vector<std::uint32_t>& chart_of) {
  std::vector<std::uint32_t> seeds;
  for (int iteration = 0; iteration <= options.relocation_iterations; ++iteration) {
    for (std::uint32_t t : order) chart_of[t] = kNone;
    Grower grower(m, options, shared_edge_bonus, chart_of);
    for (std::uint32_t s : seeds) grower.seed(grower.new_chart(), s);
    grower.run();
    for (std::uint32_t t : order) {  // faces no seed reached start charts of their own
      if (chart_of[t] != kNone) continue;
      grower.seed(grower.new_chart(), t);
      grower.run();
    }
    if (iteration == options.relocation_iterations) break;
    // Relocate: each chart's new seed is its face nearest the chart's area-weighted centroid.
    std::vector<glm::dvec3> centroid(grower.chart_count(), glm::dvec3(0.0));
    std::vector<double> weight(grower.chart_count(), 0.0);
    for (std::uint32_t t : order) {
      glm::dvec3 c = (m.positions[m.tris[t][0]] + m.positions[m.tris[t][1]] + m.positions[m.tris[t][2]]) / 3.0;
      centroid[chart_of[t]] += c * m.area[t];
      weight[chart_of[t]] += m.area[t];
    }
    std::vector<double> best(grower.chart_count(), std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> best_face(grower.chart_count(), kNone);
    for (std::uint32_t t : order) {
      std::uint32_t c = chart_of[t];
      glm::dvec3 p = (m.positions[m.tris[t][0]] + m.positions[m.tris[t][1]] + m.positions[m.tris[t][2]]) / 3.0;
      double d = glm::length(p - centroid[c] / std::max(weight[c], 1e-300));
      if (d < best[c] || (d == best[c] && t < best_face[c])) best[c] = d, best_face[c] = t;
    }
    seeds.clear();
    for (std::uint32_t f : best_face)
      if (f != kNone) seeds.push_back(f);
  }
}

}  // namespace

std::uint32_t segment(const WeldedMesh& m, const AtlasOptions& options, double shared_edge_bonus,
                      std::vector<std::uint32_t>& chart_of) {
  const std::size_t nt = m.tris.size();
  chart_of.assign(nt, kNone);
  std::vector<std::uint32_t> final_chart(nt, kNone);
  std::uint32_t charts = 0;
  planar_charts(m, options, shared_edge_bonus, chart_of, final_chart, charts);
  std::vector<std::uint32_t> order;
  for (std::uint32_t t = 0; t < nt; ++t)
    if (chart_of[t] == kNone && !m.degenerate[t]) order.push_back(t);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return m.area[a] > m.area[b]; });
  grow_charts(m, options, shared_edge_bonus, order, chart_of);
  // Number the grown charts after the planar ones, in order of first face.
  const std::uint32_t first_grown = charts;
  std::vector<std::uint32_t> renumber;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (final_chart[t] != kNone || m.degenerate[t]) continue;
    std::uint32_t c = chart_of[t];
    if (c >= renumber.size()) renumber.resize(c + 1, kNone);
    if (renumber[c] == kNone) renumber[c] = charts++;
    final_chart[t] = renumber[c];
  }
  chart_of = std::move(final_chart);
  smooth_borders(m, options, first_grown, chart_of, charts);
  merge_charts(m, options, chart_of, charts);
  return charts;
}

// The shared-edge bonuses of region growing tried with a resolution: 0.05 is the default; 0.09 makes
// straighter borders. Region growing on curved meshes is chaotic in the bonus (either value may leave one
// ragged chart that the other does not), so both are packed and the better kept.
constexpr double kSegmentations[] = {0.05, 0.09};
// Above this many charts the second segmentation is not made: there the padding, not the charts'
// borders, decides what fits.
constexpr std::size_t kMaxComparedCharts = 2000;

std::vector<Segmentation> segment_meshes(const std::vector<WeldedMesh>& welded, const AtlasOptions& options) {
  const std::size_t variants = options.resolution > 0 && !welded.empty() ? std::size(kSegmentations) : 1;
  std::vector<Segmentation> out(variants);
  for (auto& s : out) s.chart_of.resize(welded.size()), s.charts.resize(welded.size());
  tbb::parallel_for(std::size_t(0), variants * welded.size(), [&](std::size_t i) {
    const std::size_t v = i / welded.size(), m = i % welded.size();
    out[v].charts[m] = segment(welded[m], options, kSegmentations[v], out[v].chart_of[m]);
  });
  const std::size_t first = std::accumulate(out[0].charts.begin(), out[0].charts.end(), std::size_t(0));
  if (out.size() > 1 && (first > kMaxComparedCharts || out[1].chart_of == out[0].chart_of)) out.resize(1);
  return out;
}

}  // namespace kiln::atlas::detail
