// Chart geometry for packing: the minimal-area bounding rectangle (rotating calipers over the convex
// hull: the optimal rectangle has a side on a hull edge, Freeman & Shapira 1975) and the conservative
// texel footprint (every texel a triangle touches: the separating-axis test defines it, spans per column
// compute it).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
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
  std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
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

// rows(), inlined into rasterize_runs() (where it is called hundreds of thousands of times a packing).
[[gnu::always_inline]] inline bool TriangleColumns::column(int x, int& y0, int& y1) const {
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

bool TriangleColumns::rows(int x, int& y0, int& y1) const { return column(x, y0, y1); }

int footprint_side(double size) {
  // Whole texels with at least the margin free on each side, so no rounded vertex leaves the box.
  return std::max(1, int(std::ceil(size + 4.0 * kFootprintMargin)));
}

Footprint rasterize(const UnfoldedChart& chart, double angle, double scale) {
  Footprint fp = place_footprint(chart, angle, scale);
  rasterize_runs(chart, fp);
  return fp;
}

Footprint place_footprint(const UnfoldedChart& chart, double angle, double scale) {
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
  if (fp.width <= kBoxedSide && fp.height <= kBoxedSide) {  // claims its whole box
    fp.runs.assign(std::size_t(fp.width), RowRun{0, fp.height});
    fp.run_begin.resize(std::size_t(fp.width) + 1);
    std::iota(fp.run_begin.begin(), fp.run_begin.end(), 0);
  }
  return fp;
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
}  // namespace

void rasterize_runs(const UnfoldedChart& chart, Footprint& fp) {
  if (fp.indexed()) return;

  // Each column's texels as bits (64 rows a word): every triangle's rows in each column are set there,
  // then read back, column by column, as runs (touching ones merge). The scratch is kept per thread: a
  // packing rasterizes thousands of charts.
  const int w = fp.width, h = fp.height, words = (h + 63) / 64;
  thread_local std::vector<std::uint64_t> bits;
  bits.assign(std::size_t(w) * std::size_t(words), 0);
  for (const auto& t : chart.corners) {
    const TriangleColumns tri(fp.uv[std::size_t(t[0])], fp.uv[std::size_t(t[1])], fp.uv[std::size_t(t[2])]);
    for (int x = std::max(0, tri.first); x <= std::min(w - 1, tri.last); ++x) {
      int y0, y1;
      if (!tri.column(x, y0, y1)) continue;
      y0 = std::max(y0, 0), y1 = std::min(y1, h - 1);
      if (y0 <= y1) set_rows(&bits[std::size_t(x) * std::size_t(words)], y0, y1);
    }
  }
  fp.run_begin.assign(std::size_t(w) + 1, 0);
  fp.runs.clear();
  fp.runs.reserve(std::size_t(w));
  for (int x = 0; x < w; ++x) {
    append_runs(&bits[std::size_t(x) * std::size_t(words)], words, h, fp.runs);
    fp.run_begin[std::size_t(x) + 1] = int(fp.runs.size());
  }
}

void index_columns(Footprint& fp) {
  // Runs start and end where a texel differs from the one above it (rows −1 and h are empty): two passes
  // over those transitions, counting then filling, skipping eight equal texels at a time.
  const int w = fp.width, h = fp.height;
  const std::vector<std::uint8_t> empty(std::size_t(w), 0);
  auto row = [&](int y) { return y < 0 || y >= h ? empty.data() : &fp.mask[std::size_t(y) * w]; };
  auto for_each_change = [&](auto&& f) {
    for (int y = 0; y <= h; ++y) {
      const std::uint8_t *above = row(y - 1), *here = row(y);
      int x = 0;
      for (; x + 8 <= w; x += 8) {
        std::uint64_t a, b;
        std::memcpy(&a, above + x, 8);
        std::memcpy(&b, here + x, 8);
        if (a == b) continue;
        for (int k = x; k < x + 8; ++k)
          if (above[k] != here[k]) f(k, y, here[k] != 0);
      }
      for (; x < w; ++x)
        if (above[x] != here[x]) f(x, y, here[x] != 0);
    }
  };
  fp.run_begin.assign(std::size_t(w) + 1, 0);
  for_each_change([&](int x, int, bool starts) { fp.run_begin[std::size_t(x) + 1] += starts ? 1 : 0; });
  for (int x = 0; x < w; ++x) fp.run_begin[std::size_t(x) + 1] += fp.run_begin[std::size_t(x)];
  fp.runs.assign(std::size_t(fp.run_begin[std::size_t(w)]), RowRun{0, 0});
  std::vector<int> next(fp.run_begin.begin(), fp.run_begin.end() - 1);
  for_each_change([&](int x, int y, bool starts) {
    if (starts) {
      fp.runs[std::size_t(next[x])].lo = y;
    } else {
      fp.runs[std::size_t(next[x]++)].hi = y;
    }
  });
  fp.claimed_padding = -1;
}

namespace {
// Column i of the result gathers the runs of columns i − padding … i of `shape` (w columns), each
// extended by `padding` rows: the texels claimed with `padding` empty texels to the right and below.
void grow(const RowRun* runs, const int* begin, int w, int padding, ColumnRuns& out) {
  thread_local std::vector<RowRun> gather;
  out.runs.clear();
  out.begin.assign(1, 0);
  for (int i = 0; i < w + padding; ++i) {
    gather.clear();
    for (int cx = std::max(0, i - padding); cx <= std::min(i, w - 1); ++cx)
      for (int k = begin[cx]; k < begin[cx + 1]; ++k) gather.push_back({runs[k].lo, runs[k].hi + padding});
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
}
// Column runs turned by 180° (w columns, h rows): the columns in reverse order, each upside down — the
// whole list reversed and each run flipped.
void half_turn_runs(const std::vector<RowRun>& runs, const std::vector<int>& begin, int w, int h,
                    std::vector<RowRun>& out_runs, std::vector<int>& out_begin) {
  out_runs.assign(runs.rbegin(), runs.rend());
  for (auto& r : out_runs) r = {h - r.hi, h - r.lo};
  const int total = begin[std::size_t(w)];
  out_begin.resize(std::size_t(w) + 1);
  for (int x = 0; x <= w; ++x) out_begin[std::size_t(x)] = total - begin[std::size_t(w - x)];
}
}  // namespace

void claim(Footprint& fp, int padding) {
  if (fp.claimed_padding == padding) return;
  if (!fp.indexed()) index_columns(fp);
  const int w = fp.width, h = fp.height;
  const bool box = fp.runs.size() == std::size_t(w) &&
                   std::all_of(fp.runs.begin(), fp.runs.end(), [&](const RowRun& r) { return r.lo == 0 && r.hi == h; });
  if (box) {  // the whole box (small charts, see kBoxedSide): the same either way up
    for (ColumnRuns& c : fp.claimed) {
      c.runs.assign(std::size_t(w + padding), RowRun{0, h + padding});
      c.begin.resize(std::size_t(w + padding) + 1);
      std::iota(c.begin.begin(), c.begin.end(), 0);
    }
    fp.claimed_padding = padding;
    return;
  }
  grow(fp.runs.data(), fp.run_begin.data(), w, padding, fp.claimed[0]);
  thread_local ColumnRuns turned;
  half_turn_runs(fp.runs, fp.run_begin, w, h, turned.runs, turned.begin);
  grow(turned.runs.data(), turned.begin.data(), w, padding, fp.claimed[1]);
  fp.claimed_padding = padding;
}

void rotate_half_turn(Footprint& fp) {
  fp.turned = !fp.turned;
  std::swap(fp.claimed[0], fp.claimed[1]);
  std::reverse(fp.mask.begin(), fp.mask.end());  // (x, y) → (w−1−x, h−1−y)
  for (auto& p : fp.uv) p = glm::dvec2(fp.width, fp.height) - p;
  if (!fp.indexed()) return;
  std::vector<RowRun> runs;
  std::vector<int> begin;
  half_turn_runs(fp.runs, fp.run_begin, fp.width, fp.height, runs, begin);
  fp.runs = std::move(runs);
  fp.run_begin = std::move(begin);
}

void adopt_runs(Footprint& into, const Footprint& from) {
  if (into.indexed() || into.turned || !from.indexed() || from.width != into.width || from.height != into.height) return;
  if (from.turned) {
    half_turn_runs(from.runs, from.run_begin, from.width, from.height, into.runs, into.run_begin);
  } else {
    into.runs = from.runs;
    into.run_begin = from.run_begin;
  }
  into.claimed_padding = from.claimed_padding;
  into.claimed[0] = from.claimed[from.turned ? 1 : 0];
  into.claimed[1] = from.claimed[from.turned ? 0 : 1];
}

}  // namespace kiln::atlas::detail
