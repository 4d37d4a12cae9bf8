// Chart geometry for packing: the minimal-area bounding rectangle (rotating calipers over the convex
// hull: the optimal rectangle has a side on a hull edge, Freeman & Shapira 1975) and the conservative
// texel footprint (every texel a triangle touches: the separating-axis test defines it, spans per column
// compute it).
#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

constexpr double kFootprintMargin = 1e-3;  // texels

double cross(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain, counter-clockwise, without collinear points.
std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(),
            [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<glm::dvec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

double min_area_rect_angle(const std::vector<glm::dvec2>& points) {
  std::vector<glm::dvec2> hull = convex_hull(points);
  double best_area = std::numeric_limits<double>::infinity(), best_angle = 0.0;
  bool best_wide = false;
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < std::max<std::size_t>(n, 1); ++i) {
    double angle = 0.0;
    if (n >= 2) {
      glm::dvec2 e = hull[(i + 1) % n] - hull[i];
      angle = -std::atan2(e.y, e.x);  // turns this hull edge onto the x axis
    }
    double c = std::cos(angle), s = std::sin(angle);
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& p : hull) {
      glm::dvec2 r(c * p.x - s * p.y, s * p.x + c * p.y);
      lo = glm::min(lo, r), hi = glm::max(hi, r);
    }
    double area = (hi.x - lo.x) * (hi.y - lo.y);
    if (area < best_area * (1.0 - 1e-9)) {
      best_area = area;
      best_angle = angle;
      best_wide = (hi.x - lo.x) > (hi.y - lo.y);
    }
  }
  return best_wide ? best_angle + M_PI / 2.0 : best_angle;  // longer side vertical
}

bool triangle_touches_texel(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, int x, int y) {
  // The square grown by kFootprintMargin: UVs are stored as floats, which can move a vertex by ~1e-4
  // texel on a 4096² page, so the footprint must hold every texel a rounded triangle can reach.
  const double x0 = x - kFootprintMargin, x1 = x + 1 + kFootprintMargin;
  const double y0 = y - kFootprintMargin, y1 = y + 1 + kFootprintMargin;
  if (std::max({a.x, b.x, c.x}) < x0 || std::min({a.x, b.x, c.x}) > x1) return false;
  if (std::max({a.y, b.y, c.y}) < y0 || std::min({a.y, b.y, c.y}) > y1) return false;
  const glm::dvec2 v[3] = {a, b, c};
  const glm::dvec2 corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int e = 0; e < 3; ++e) {
    glm::dvec2 d = v[(e + 1) % 3] - v[e];
    glm::dvec2 axis(-d.y, d.x);
    if (axis.x == 0.0 && axis.y == 0.0) continue;
    double t0 = glm::dot(axis, v[0]), tmin = t0, tmax = t0;
    for (int k = 1; k < 3; ++k) {
      double t = glm::dot(axis, v[k]);
      tmin = std::min(tmin, t), tmax = std::max(tmax, t);
    }
    double bmin = std::numeric_limits<double>::infinity(), bmax = -bmin;
    for (const auto& q : corners) {
      double t = glm::dot(axis, q);
      bmin = std::min(bmin, t), bmax = std::max(bmax, t);
    }
    if (bmax < tmin || bmin > tmax) return false;
  }
  return true;
}

TriangleColumns::TriangleColumns(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) : a_(a), b_(b), c_(c) {
  if (b_.x < a_.x) std::swap(a_, b_);
  if (c_.x < b_.x) std::swap(b_, c_);
  if (b_.x < a_.x) std::swap(a_, b_);
  if (c_.x > a_.x) ac_ = (c_.y - a_.y) / (c_.x - a_.x);
  if (b_.x > a_.x) ab_ = (b_.y - a_.y) / (b_.x - a_.x);
  if (c_.x > b_.x) bc_ = (c_.y - b_.y) / (c_.x - b_.x);
  ymin_ = std::min({a_.y, b_.y, c_.y});
  ymax_ = std::max({a_.y, b_.y, c_.y});
  // Column x's grown square reaches [x − m, x + 1 + m] in x.
  first = int(std::ceil(a_.x - 1.0 - kFootprintMargin));
  last = int(std::floor(c_.x + kFootprintMargin));
}

namespace {
// floor and ceil of texel coordinates (small: no overflow), without the library calls.
int floor_int(double v) {
  const int i = int(v);
  return i - (v < double(i) ? 1 : 0);
}
int ceil_int(double v) {
  const int i = int(v);
  return i + (v > double(i) ? 1 : 0);
}
}  // namespace

bool TriangleColumns::rows(int x, int& y0, int& y1) const {
  // The triangle meets the grown square of (x, y) exactly when its part inside the grown column
  // [x − m, x + 1 + m] reaches [y − m, y + 1 + m] in y: that part is convex, and its y-extent is that of
  // its cross-sections at the column's sides (clamped to the triangle: u0, u1 lie in [a.x, c.x]) and of
  // b when b lies between them. A cross-section has one end on the long edge a–c and the other on a–b
  // or b–c; a vertical edge is a whole triangle in one column (or its other end is on the long edge).
  const double u0 = std::max(x - kFootprintMargin, a_.x), u1 = std::min(x + 1 + kFootprintMargin, c_.x);
  if (!(u0 <= u1)) return false;
  double lo, hi;
  if (u0 == a_.x && u1 == c_.x) {  // the whole triangle lies in the column
    lo = ymin_, hi = ymax_;
  } else {
    const double l0 = a_.y + (u0 - a_.x) * ac_, l1 = a_.y + (u1 - a_.x) * ac_;
    const double s0 = u0 < b_.x ? a_.y + (u0 - a_.x) * ab_ : b_.y + (u0 - b_.x) * bc_;
    const double s1 = u1 < b_.x ? a_.y + (u1 - a_.x) * ab_ : b_.y + (u1 - b_.x) * bc_;
    lo = std::min(std::min(l0, l1), std::min(s0, s1));
    hi = std::max(std::max(l0, l1), std::max(s0, s1));
    if (b_.x > u0 && b_.x < u1) lo = std::min(lo, b_.y), hi = std::max(hi, b_.y);
  }
  y0 = ceil_int(lo - 1.0 - kFootprintMargin);
  y1 = floor_int(hi + kFootprintMargin);
  return y0 <= y1;
}

int footprint_side(double size) {
  // Whole texels with at least the margin free on each side, so no rounded vertex leaves the box.
  return std::max(1, int(std::ceil(size + 4.0 * kFootprintMargin)));
}

bool Footprint::at(int x, int y) const {
  for (const RowRun& r : texels.column(x))
    if (y >= r.lo && y < r.hi) return true;
  return false;
}

namespace {
// Appends the runs of a column of `rows` rows (`words` words; no bit set at or above `rows`), bottom up.
void append_runs(const std::uint64_t* line, int words, int rows, std::vector<RowRun>& out) {
  // The first row from `y` on whose bit is `set` (`rows` when none).
  auto next = [&](int y, bool set) {
    int k = y >> 6;
    if (k >= words) return rows;
    std::uint64_t v = (set ? line[k] : ~line[k]) & (~std::uint64_t(0) << (y & 63));
    while (v == 0) {
      if (++k == words) return rows;
      v = set ? line[k] : ~line[k];
    }
    return std::min(rows, k * 64 + std::countr_zero(v));
  };
  for (int y = next(0, true); y < rows;) {
    const int end = next(y, false);
    out.push_back({y, end});
    y = next(end, true);
  }
}

ColumnRuns whole_box(int width, int height) {
  ColumnRuns box;
  box.runs.assign(std::size_t(width), RowRun{0, height});
  box.begin.resize(std::size_t(width) + 1);
  std::iota(box.begin.begin(), box.begin.end(), 0);
  return box;
}

// Each column's texels as bits (64 rows a word): every triangle's rows in each column are set there,
// then read back, column by column, as runs (touching ones merge).
ColumnRuns touched_texels(const UnfoldedChart& chart, const Footprint& fp) {
  const int w = fp.width, h = fp.height, words = (h + 63) / 64;
  thread_local std::vector<std::uint64_t> bits;  // scratch: thousands of charts per packing
  bits.assign(std::size_t(w) * std::size_t(words), 0);
  for (const auto& t : chart.corners) {
    const TriangleColumns tri(fp.uv[std::size_t(t[0])], fp.uv[std::size_t(t[1])], fp.uv[std::size_t(t[2])]);
    for (int x = std::max(0, tri.first); x <= std::min(w - 1, tri.last); ++x) {
      int y0, y1;
      if (!tri.rows(x, y0, y1)) continue;
      y0 = std::max(y0, 0), y1 = std::min(y1, h - 1);
      if (y0 <= y1) set_rows(&bits[std::size_t(x) * std::size_t(words)], y0, y1);
    }
  }
  ColumnRuns out;
  out.begin.assign(std::size_t(w) + 1, 0);
  out.runs.reserve(std::size_t(w));
  for (int x = 0; x < w; ++x) {
    append_runs(&bits[std::size_t(x) * std::size_t(words)], words, h, out.runs);
    out.begin[std::size_t(x) + 1] = int(out.runs.size());
  }
  return out;
}
}  // namespace

Footprint rasterize(const UnfoldedChart& chart, double angle, double scale) {
  Footprint fp;
  const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
  fp.uv.resize(chart.uv.size());
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < chart.uv.size(); ++i) {
    const auto& p = chart.uv[i];
    fp.uv[i] = glm::dvec2(c * p.x - s * p.y, s * p.x + c * p.y);
    lo = glm::min(lo, fp.uv[i]), hi = glm::max(hi, fp.uv[i]);
  }
  const glm::dvec2 size = hi - lo;
  fp.width = footprint_side(size.x);
  fp.height = footprint_side(size.y);
  // Centre the chart in its whole-texel box.
  const glm::dvec2 offset = glm::dvec2((fp.width - size.x) * 0.5, (fp.height - size.y) * 0.5) - lo;
  for (auto& p : fp.uv) p += offset;
  const bool boxed = fp.width <= kBoxedSide && fp.height <= kBoxedSide;
  fp.texels = boxed ? whole_box(fp.width, fp.height) : touched_texels(chart, fp);
  return fp;
}

Footprint footprint_from_mask(int width, int height, const std::vector<std::uint8_t>& mask) {
  Footprint fp;
  fp.width = width, fp.height = height;
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      if (!mask[std::size_t(y) * std::size_t(width) + std::size_t(x)]) continue;
      auto& runs = fp.texels.runs;
      if (runs.size() > std::size_t(fp.texels.begin.back()) && runs.back().hi == y) {
        runs.back().hi = y + 1;
      } else {
        runs.push_back({y, y + 1});
      }
    }
    fp.texels.begin.push_back(int(fp.texels.runs.size()));
  }
  return fp;
}

ColumnRuns half_turn(const ColumnRuns& in, int height) {
  // The columns in reverse order, each upside down: the whole list reversed and each run flipped.
  const int w = in.width();
  ColumnRuns out;
  out.runs.assign(in.runs.rbegin(), in.runs.rend());
  for (auto& r : out.runs) r = {height - r.hi, height - r.lo};
  const int total = in.begin[std::size_t(w)];
  out.begin.resize(std::size_t(w) + 1);
  for (int x = 0; x <= w; ++x) out.begin[std::size_t(x)] = total - in.begin[std::size_t(w - x)];
  return out;
}

ColumnRuns claimed(const ColumnRuns& in, int height, int padding) {
  const int w = in.width();
  const bool box =
      in.runs.size() == std::size_t(w) &&
      std::all_of(in.runs.begin(), in.runs.end(), [&](const RowRun& r) { return r.lo == 0 && r.hi == height; });
  if (box) return whole_box(w + padding, height + padding);
  // Column i gathers the runs of columns i − padding … i, each extended by `padding` rows.
  thread_local std::vector<RowRun> gather;
  ColumnRuns out;
  for (int i = 0; i < w + padding; ++i) {
    gather.clear();
    for (int cx = std::max(0, i - padding); cx <= std::min(i, w - 1); ++cx)
      for (const RowRun& r : in.column(cx)) gather.push_back({r.lo, r.hi + padding});
    std::sort(gather.begin(), gather.end(), [](const RowRun& a, const RowRun& b) { return a.lo < b.lo; });
    const std::size_t first = out.runs.size();
    for (const RowRun& r : gather) {
      if (out.runs.size() > first && r.lo <= out.runs.back().hi) {
        out.runs.back().hi = std::max(out.runs.back().hi, r.hi);
      } else {
        out.runs.push_back(r);
      }
    }
    out.begin.push_back(int(out.runs.size()));
  }
  return out;
}

void turn_half(Footprint& fp) {
  for (auto& p : fp.uv) p = glm::dvec2(fp.width, fp.height) - p;
  fp.texels = half_turn(fp.texels, fp.height);
}

}  // namespace kiln::atlas::detail
