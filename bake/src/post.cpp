// Stages 5–7: dilation, seam stitching, denoising (post.h).
#include "post.h"

#include "lights.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace kiln::bake::detail {

namespace {

bool holds_value(TexelState s) { return s == TexelState::valid || s == TexelState::dilated; }

constexpr int kNeighbours[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};

// One ring of dilation into the texels `target` accepts, from texels that held a value before the ring.
// Only `candidates` (ascending) are tried; returns the texels the ring filled. A texel filled in ring r
// has a neighbour filled in ring r − 1 (or it would have been filled then), so after the first ring the
// candidates are the neighbours of the last ring's texels (ring_neighbours).
template <class Target>
std::vector<std::size_t> dilate_ring(Page& page, std::vector<char>& filled, std::span<const std::size_t> candidates,
                                     Target target) {
  const int W = page.width, H = page.height;
  std::vector<std::size_t> newly;
  std::vector<glm::vec3> new_direct, new_indirect;
  std::vector<float> new_ao;
  std::vector<glm::mat3> new_direction;
  std::vector<glm::vec4> new_mask;
  std::vector<std::int32_t> new_chart;
  const bool directional = !page.direction.empty(), masked = !page.shadowmask.empty();
  for (const std::size_t i : candidates) {
    if (filled[i] || !target(i)) continue;
    const int x = int(i % std::size_t(W)), y = int(i / std::size_t(W));
    std::int32_t chart = page.chart[i];
    glm::vec3 d(0.0f), ind(0.0f);
    glm::mat3 dir(0.0f);
    glm::vec4 mask(0.0f);
    float ao = 0.0f;
    int n = 0;
    for (const auto& o : kNeighbours) {
      const int nx = x + o[0], ny = y + o[1];
      if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
      const std::size_t j = std::size_t(ny) * W + nx;
      if (!filled[j]) continue;
      if (chart < 0) chart = page.chart[j];  // an empty texel joins the first chart that reaches it
      if (page.chart[j] != chart) continue;
      d += page.direct[j];
      ind += page.indirect[j];
      if (!page.ao.empty()) ao += page.ao[j];
      if (directional) dir += page.direction[j];
      if (masked) mask += page.shadowmask[j];
      ++n;
    }
    if (n == 0) continue;
    newly.push_back(i);
    new_direct.push_back(d / float(n));
    new_indirect.push_back(ind / float(n));
    new_ao.push_back(ao / float(n));
    if (directional) new_direction.push_back(dir * (1.0f / float(n)));
    if (masked) new_mask.push_back(mask / float(n));
    new_chart.push_back(chart);
  }
  for (std::size_t k = 0; k < newly.size(); ++k) {
    const std::size_t i = newly[k];
    filled[i] = 1;
    page.direct[i] = new_direct[k];
    page.indirect[i] = new_indirect[k];
    page.irradiance[i] = new_direct[k] + new_indirect[k];
    if (!page.ao.empty()) page.ao[i] = new_ao[k];
    if (directional) page.direction[i] = new_direction[k];
    if (masked) page.shadowmask[i] = new_mask[k];
    page.chart[i] = new_chart[k];
    if (page.state[i] == TexelState::empty) page.state[i] = TexelState::dilated;
  }
  return newly;
}

// The texels not yet filled next to those of `ring`, ascending and each once.
std::vector<std::size_t> ring_neighbours(const Page& page, const std::vector<char>& filled,
                                         std::span<const std::size_t> ring) {
  const int W = page.width, H = page.height;
  std::vector<std::size_t> out;
  for (const std::size_t i : ring) {
    const int x = int(i % std::size_t(W)), y = int(i / std::size_t(W));
    for (const auto& o : kNeighbours) {
      const int nx = x + o[0], ny = y + o[1];
      if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
      const std::size_t j = std::size_t(ny) * W + nx;
      if (!filled[j]) out.push_back(j);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Rings of dilation into the texels `target` accepts, until one fills nothing or `max_rings` have run.
template <class Target>
void dilate_rings(Page& page, std::vector<char>& filled, int max_rings, Target target) {
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < filled.size(); ++i)
    if (!filled[i] && target(i)) candidates.push_back(i);
  for (int ring = 0; ring < max_rings && !candidates.empty(); ++ring) {
    const std::vector<std::size_t> newly = dilate_ring(page, filled, candidates, target);
    candidates = ring_neighbours(page, filled, newly);
  }
}

// Invalid texels that no valid texel of their chart reached (a chart narrower than a texel, or one wholly
// inside geometry) take the value of the nearest valid texel in 3-D, on any chart or page: a grid of
// the valid texels' positions, searched in growing shells of cells.
void fill_from_nearest(std::span<Page> pages, std::vector<std::vector<char>>& filled, float texel_size) {
  const float cell = 2.0f * std::max(texel_size, 1e-6f);
  auto key = [&](const glm::vec3& p) {
    const glm::ivec3 c(glm::floor(p / cell));
    return std::array<int, 3>{c.x, c.y, c.z};
  };
  bool any_unreached = false;
  for (std::uint32_t p = 0; p < pages.size(); ++p)
    for (std::uint32_t i = 0; i < pages[p].state.size(); ++i)
      any_unreached = any_unreached || (pages[p].state[i] == TexelState::invalid && !filled[p][i]);
  if (!any_unreached) return;
  // The grid: the valid texels sorted by cell (then page and texel, for a deterministic order).
  struct Entry {
    std::array<int, 3> cell;
    std::uint32_t page, texel;
    bool operator<(const Entry& o) const { return std::tie(cell, page, texel) < std::tie(o.cell, o.page, o.texel); }
  };
  std::vector<Entry> grid;
  for (std::uint32_t p = 0; p < pages.size(); ++p)
    for (std::uint32_t i = 0; i < pages[p].state.size(); ++i)
      if (pages[p].state[i] == TexelState::valid) grid.push_back({key(pages[p].position[i]), p, i});
  if (grid.empty()) return;
  std::sort(grid.begin(), grid.end());
  auto in_cell = [&](const std::array<int, 3>& c) {
    const auto first = std::lower_bound(grid.begin(), grid.end(), Entry{c, 0, 0});
    auto last = first;
    while (last != grid.end() && last->cell == c) ++last;
    return std::span<const Entry>(first, last);
  };
  constexpr int kMaxShell = 16;
  for (std::uint32_t p = 0; p < pages.size(); ++p) {
    Page& page = pages[p];
    for (std::uint32_t i = 0; i < page.state.size(); ++i) {
      if (page.state[i] != TexelState::invalid || filled[p][i]) continue;
      const glm::vec3 at = page.position[i];
      const auto c = key(at);
      float best = std::numeric_limits<float>::infinity();
      std::pair<std::uint32_t, std::uint32_t> from{0, 0};
      // A texel found in shell r may be beaten by one in shell r + 1 (the cells are cubes): look one further.
      for (int r = 0; r <= kMaxShell && !(best < float(r - 1) * cell * float(r - 1) * cell); ++r)
        for (int dz = -r; dz <= r; ++dz)
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
              for (const Entry& e : in_cell({c[0] + dx, c[1] + dy, c[2] + dz})) {
                const glm::vec3 d = pages[e.page].position[e.texel] - at;
                if (glm::dot(d, d) < best) best = glm::dot(d, d), from = {e.page, e.texel};
              }
            }
      if (!std::isfinite(best)) continue;
      const Page& src = pages[from.first];
      page.direct[i] = src.direct[from.second];
      page.indirect[i] = src.indirect[from.second];
      page.irradiance[i] = src.irradiance[from.second];
      if (!page.ao.empty() && !src.ao.empty()) page.ao[i] = src.ao[from.second];
      if (!page.direction.empty() && !src.direction.empty()) page.direction[i] = src.direction[from.second];
      if (!page.shadowmask.empty() && !src.shadowmask.empty()) page.shadowmask[i] = src.shadowmask[from.second];
      filled[p][i] = 1;
    }
  }
}

}  // namespace

void dilate(std::span<Page> pages, int padding, float texel_size) {
  std::vector<std::vector<char>> filled(pages.size());
  for (std::size_t p = 0; p < pages.size(); ++p) {
    Page& page = pages[p];
    filled[p].resize(page.state.size());
    for (std::size_t i = 0; i < page.state.size(); ++i) filled[p][i] = page.state[i] == TexelState::valid;
    // Invalid texels inside charts, from their own chart only.
    dilate_rings(page, filled[p], std::numeric_limits<int>::max(),
                 [&](std::size_t i) { return page.state[i] == TexelState::invalid; });
  }
  fill_from_nearest(pages, filled, texel_size);
  for (std::size_t p = 0; p < pages.size(); ++p) {
    Page& page = pages[p];
    for (std::size_t i = 0; i < page.state.size(); ++i)
      if (page.state[i] == TexelState::invalid) filled[p][i] = 1;  // unreachable ones stay 0 but block nothing
    dilate_rings(page, filled[p], std::max(1, padding),
                 [&](std::size_t i) { return page.state[i] == TexelState::empty; });
  }
}

namespace {

struct EdgeKey {
  std::array<std::int64_t, 6> q;
  bool operator==(const EdgeKey&) const = default;
};
struct EdgeKeyHash {
  std::size_t operator()(const EdgeKey& k) const {
    std::size_t h = 1469598103934665603ull;
    for (auto v : k.q) h = (h ^ std::size_t(v)) * 1099511628211ull;
    return h;
  }
};

struct EdgeSide {
  int page;
  glm::vec2 uv0, uv1;  // texel space, in key order
  glm::vec3 normal;
};

}  // namespace

std::vector<Seam> find_seams(const SceneSurfaces& surfaces, const atlas::Atlas& atlas,
                             std::span<const std::size_t> instance_of_mesh, float hard_angle_degrees) {
  // Positions quantized to 2^-20 of the largest coordinate magnitude, so copies of a vertex meet.
  double extent = 0;
  for (std::size_t m = 0; m < atlas.meshes.size(); ++m)
    for (const auto& p : surfaces.scene().instances[instance_of_mesh[m]].positions)
      extent = std::max({extent, std::fabs(double(p.x)), std::fabs(double(p.y)), std::fabs(double(p.z))});
  const double step = std::max(extent, 1e-9) * std::ldexp(1.0, -20);
  auto quantize = [&](const glm::vec3& p) {
    return std::array<std::int64_t, 3>{std::llround(p.x / step), std::llround(p.y / step), std::llround(p.z / step)};
  };
  std::unordered_map<EdgeKey, std::vector<EdgeSide>, EdgeKeyHash> edges;
  const glm::vec2 size(float(atlas.width), float(atlas.height));
  for (std::size_t m = 0; m < atlas.meshes.size(); ++m) {
    const auto& mesh = atlas.meshes[m];
    const auto instance = std::uint32_t(instance_of_mesh[m]);
    const auto& positions = surfaces.scene().instances[instance].positions;
    for (std::size_t t = 0; 3 * t + 2 < mesh.indices.size(); ++t) {
      if (surfaces.area(instance, std::uint32_t(t)) <= 0.0f) continue;
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t va = mesh.indices[3 * t + e], vb = mesh.indices[3 * t + (e + 1) % 3];
        auto qa = quantize(positions[mesh.vertex_ref[va]]), qb = quantize(positions[mesh.vertex_ref[vb]]);
        glm::vec2 ua = mesh.uv[va] * size, ub = mesh.uv[vb] * size;
        if (qb < qa) {
          std::swap(qa, qb);
          std::swap(ua, ub);
        }
        if (qa == qb) continue;
        edges[EdgeKey{{qa[0], qa[1], qa[2], qb[0], qb[1], qb[2]}}].push_back(
            {mesh.page, ua, ub, surfaces.face_normal(instance, std::uint32_t(t))});
      }
    }
  }
  const float cos_hard = std::cos(hard_angle_degrees * 3.14159265f / 180.0f);
  std::vector<Seam> seams;
  for (const auto& [key, sides] : edges) {
    if (sides.size() != 2) continue;  // boundary or non-manifold: nothing to agree with
    const EdgeSide &a = sides[0], &b = sides[1];
    const bool same_uv = a.page == b.page && glm::all(glm::lessThan(glm::abs(a.uv0 - b.uv0), glm::vec2(1e-4f))) &&
                         glm::all(glm::lessThan(glm::abs(a.uv1 - b.uv1), glm::vec2(1e-4f)));
    if (same_uv || glm::dot(a.normal, b.normal) < cos_hard) continue;
    seams.push_back({a.page, b.page, a.uv0, a.uv1, b.uv0, b.uv1});
  }
  // The hash map's order is not portable: sort for deterministic output.
  std::sort(seams.begin(), seams.end(), [](const Seam& x, const Seam& y) {
    return std::tie(x.page_a, x.a0.x, x.a0.y, x.a1.x, x.a1.y, x.b0.x, x.b0.y) <
           std::tie(y.page_a, y.a0.x, y.a0.y, y.a1.x, y.a1.y, y.b0.x, y.b0.y);
  });
  return seams;
}

namespace {

struct Tap {
  std::uint32_t page;
  std::uint32_t texel;
  float weight;
};

// The bilinear taps at texel-space point q (texel centres at i + 0.5) on texels that hold a value,
// weights renormalized; none when no tap holds one.
int bilinear_taps(const Page& page, std::uint32_t page_index, glm::vec2 q, Tap* out) {
  const float x = q.x - 0.5f, y = q.y - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - float(x0), fy = y - float(y0);
  int n = 0;
  float total = 0;
  for (int k = 0; k < 4; ++k) {
    const int xi = std::clamp(x0 + (k & 1), 0, page.width - 1), yi = std::clamp(y0 + (k >> 1), 0, page.height - 1);
    const float w = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
    const std::uint32_t i = std::uint32_t(yi * page.width + xi);
    if (w <= 0.0f || !holds_value(page.state[i])) continue;
    out[n++] = {page_index, i, w};
    total += w;
  }
  for (int k = 0; k < n; ++k) out[k].weight /= total;
  return n;
}

}  // namespace

glm::vec3 sample_page(const Page& page, glm::vec2 uv) {
  Tap taps[4];
  const int n = bilinear_taps(page, 0, {uv.x * float(page.width), uv.y * float(page.height)}, taps);
  glm::vec3 e(0.0f);
  for (int k = 0; k < n; ++k) e += taps[k].weight * page.irradiance[taps[k].texel];
  return e;
}

void stitch_seams(std::span<Page> pages, std::span<const Seam> seams, int iterations) {
  struct Pair {
    std::array<Tap, 4> a, b;
    int na, nb;
  };
  std::vector<Pair> pairs;
  for (const Seam& s : seams) {
    const float len = std::max(glm::length(s.a1 - s.a0), glm::length(s.b1 - s.b0));
    const int n = std::max(2, int(std::ceil(2.0f * len)) + 1);
    for (int k = 0; k < n; ++k) {
      const float t = (k + 0.5f) / float(n);
      Pair p;
      p.na = bilinear_taps(pages[s.page_a], std::uint32_t(s.page_a), s.a0 + t * (s.a1 - s.a0), p.a.data());
      p.nb = bilinear_taps(pages[s.page_b], std::uint32_t(s.page_b), s.b0 + t * (s.b1 - s.b0), p.b.data());
      if (p.na > 0 && p.nb > 0) pairs.push_back(p);
    }
  }
  if (pairs.empty()) return;

  // Every texel under a tap once, in (page, texel) order; each tap's slot is its place in that list.
  auto key = [](const Tap& t) { return std::uint64_t(t.page) << 32 | t.texel; };
  std::vector<std::uint64_t> touched;
  for (const Pair& p : pairs) {
    for (int k = 0; k < p.na; ++k) touched.push_back(key(p.a[k]));
    for (int k = 0; k < p.nb; ++k) touched.push_back(key(p.b[k]));
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  auto slot = [&](const Tap& t) {
    return std::uint32_t(std::lower_bound(touched.begin(), touched.end(), key(t)) - touched.begin());
  };
  std::vector<std::array<std::uint32_t, 8>> slots(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    for (int k = 0; k < pairs[i].na; ++k) slots[i][k] = slot(pairs[i].a[k]);
    for (int k = 0; k < pairs[i].nb; ++k) slots[i][4 + k] = slot(pairs[i].b[k]);
  }

  struct Accum {
    glm::vec3 direct{0.0f}, indirect{0.0f};
    float ao = 0.0f, weight = 0.0f;
  };
  std::vector<Accum> acc(touched.size());
  for (int it = 0; it < iterations; ++it) {
    std::fill(acc.begin(), acc.end(), Accum{});
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const Pair& p = pairs[i];
      auto lookup = [&](const std::array<Tap, 4>& taps, int n, glm::vec3& d, glm::vec3& ind, float& ao) {
        d = ind = glm::vec3(0.0f);
        ao = 0.0f;
        for (int k = 0; k < n; ++k) {
          const Page& pg = pages[taps[k].page];
          d += taps[k].weight * pg.direct[taps[k].texel];
          ind += taps[k].weight * pg.indirect[taps[k].texel];
          if (!pg.ao.empty()) ao += taps[k].weight * pg.ao[taps[k].texel];
        }
      };
      glm::vec3 da, ia, db, ib;
      float aa, ab;
      lookup(p.a, p.na, da, ia, aa);
      lookup(p.b, p.nb, db, ib, ab);
      // Each side wants to move by half the difference.
      auto push = [&](const std::array<Tap, 4>& taps, int n, const std::uint32_t* to, glm::vec3 dd, glm::vec3 di,
                      float dao) {
        for (int k = 0; k < n; ++k) {
          Accum& a = acc[to[k]];
          a.direct += taps[k].weight * dd;
          a.indirect += taps[k].weight * di;
          a.ao += taps[k].weight * dao;
          a.weight += taps[k].weight;
        }
      };
      push(p.a, p.na, &slots[i][0], 0.5f * (db - da), 0.5f * (ib - ia), 0.5f * (ab - aa));
      push(p.b, p.nb, &slots[i][4], 0.5f * (da - db), 0.5f * (ia - ib), 0.5f * (aa - ab));
    }
    for (std::size_t t = 0; t < touched.size(); ++t) {
      const Accum& a = acc[t];
      if (a.weight <= 0.0f) continue;
      Page& pg = pages[touched[t] >> 32];
      const std::size_t texel = touched[t] & 0xffffffffu;
      const float inv = 1.0f / a.weight;
      pg.direct[texel] = glm::max(pg.direct[texel] + a.direct * inv, glm::vec3(0.0f));
      pg.indirect[texel] = glm::max(pg.indirect[texel] + a.indirect * inv, glm::vec3(0.0f));
      pg.irradiance[texel] = pg.direct[texel] + pg.indirect[texel];
      if (!pg.ao.empty()) pg.ao[texel] = std::clamp(pg.ao[texel] + a.ao * inv, 0.0f, 1.0f);
    }
  }
}

void find_regions(Page& page, const std::vector<char>& split) {
  const int W = page.width, H = page.height;
  page.region.assign(page.state.size(), -1);
  auto joins = [&](std::size_t i) { return page.state[i] == TexelState::valid && !split[i]; };
  std::vector<std::size_t> stack;
  std::int32_t next = 0;
  for (std::size_t seed = 0; seed < page.state.size(); ++seed) {
    if (!joins(seed) || page.region[seed] >= 0) continue;
    page.region[seed] = next;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      const int x = int(i % std::size_t(W)), y = int(i / std::size_t(W));
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
        const std::size_t j = std::size_t(ny[k]) * std::size_t(W) + std::size_t(nx[k]);
        if (page.region[j] >= 0 || !joins(j) || page.chart[j] != page.chart[i]) continue;
        page.region[j] = next;
        stack.push_back(j);
      }
    }
    ++next;
  }
}

namespace {

// exp(−x) for the filter's position weight, as (1 − x/8)^8: within 0.02 of it everywhere, 0 beyond x = 8,
// and a fifth of the cost (the filter evaluates it 25 times per texel and level).
float falloff(float x) {
  if (!(x < 8.0f)) return 0.0f;
  float f = 1.0f - 0.125f * x;
  f *= f;
  f *= f;
  return f * f;
}

constexpr float kKernel[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};

// How much texel j counts for texel i, before the B3 spline's weight: normal^32 (creases get none) and
// the falloff of their distance.
float guide_weight(const FilterGuide::Texel& gi, const FilterGuide::Texel& gj, float inv_two_sigma2) {
  const float nd = std::max(0.0f, glm::dot(gi.normal, gj.normal));
  const glm::vec3 dp = gi.position - gj.position;
  float nd32 = nd;
  for (int square = 0; square < 5; ++square) nd32 *= nd32;
  return nd32 * falloff(glm::dot(dp, dp) * inv_two_sigma2);
}

float inv_two_sigma2(float texel_size, int step) {
  const float sigma_p = 2.0f * std::max(texel_size, 1e-6f);
  return 1.0f / (2.0f * sigma_p * sigma_p * float(step * step));
}

}  // namespace

FilterGuide::FilterGuide(const Page& page) : width(page.width), height(page.height), texels(page.region.size()) {
  for (std::size_t i = 0; i < texels.size(); ++i) {
    if (page.region[i] < 0) continue;
    texels[i] = {page.position[i], page.region[i], page.normal[i], 0.0f};
  }
}

namespace {

// One level of the à-trous filter (step 2^level); with `variance`, also that of the result, as if the
// texels' noise were independent.
void filter_level(const FilterGuide& guide, float texel_size, std::vector<glm::vec3>& values, int level,
                  std::vector<float>* variance = nullptr) {
  const int W = guide.width, H = guide.height;
  const float* kernel = kKernel;
  const int step = 1 << level;
  const std::vector<glm::vec3> src = values;
  const std::vector<float> var_src = variance ? *variance : std::vector<float>();
  const float spread = inv_two_sigma2(texel_size, step);
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < W; ++x) {
        const std::size_t i = std::size_t(y) * W + x;
        const FilterGuide::Texel& gi = guide.texels[i];
        if (gi.region < 0) continue;
        glm::vec3 sum(0.0f);
        float wsum = 0.0f, var_sum = 0.0f;
        for (int dy = -2; dy <= 2; ++dy) {
          const int ny = y + dy * step;
          if (ny < 0 || ny >= H) continue;
          for (int dx = -2; dx <= 2; ++dx) {
            const int nx = x + dx * step;
            if (nx < 0 || nx >= W) continue;
            const std::size_t j = std::size_t(ny) * W + nx;
            const FilterGuide::Texel& gj = guide.texels[j];
            if (gj.region != gi.region) continue;
            const float w = kernel[dx + 2] * kernel[dy + 2] * guide_weight(gi, gj, spread);
            sum += w * src[j];
            wsum += w;
            if (variance) var_sum += w * w * var_src[j];
          }
        }
        if (wsum > 0.0f) values[i] = sum / wsum;
        if (variance && wsum > 0.0f) (*variance)[i] = var_sum / (wsum * wsum);
      }
    }
  });
}

}  // namespace

void filter_indirect(const FilterGuide& guide, float texel_size, std::vector<glm::vec3>& values, int levels) {
  for (int level = 0; level < levels; ++level) filter_level(guide, texel_size, values, level);
}

FirstLevelFilter::FirstLevelFilter(const Page& page, float texel_size) : width_(page.width) {
  const FilterGuide guide(page);
  const int W = guide.width, H = guide.height;
  for (std::size_t i = 0; i < guide.texels.size(); ++i)
    if (guide.texels[i].region >= 0) texel_.push_back(std::uint32_t(i));
  weight_.resize(texel_.size());
  const float to_code = 255.0f / (kKernel[2] * kKernel[2]);  // the centre tap's weight is the largest
  const float inv2s2 = inv_two_sigma2(texel_size, 1);
  tbb::parallel_for(std::size_t(0), texel_.size(), [&](std::size_t k) {
    const int x = int(texel_[k] % std::uint32_t(W)), y = int(texel_[k] / std::uint32_t(W));
    const FilterGuide::Texel& gi = guide.texels[texel_[k]];
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int nx = x + dx, ny = y + dy;
        std::uint8_t& code = weight_[k][std::size_t(5 * (dy + 2) + dx + 2)];
        code = 0;
        if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
        const FilterGuide::Texel& gj = guide.texels[std::size_t(ny) * std::size_t(W) + std::size_t(nx)];
        if (gj.region != gi.region) continue;
        const float w = kKernel[dx + 2] * kKernel[dy + 2] * guide_weight(gi, gj, inv2s2);
        code = std::uint8_t(std::min(255.0f, std::round(w * to_code)));
      }
  });
}

void FirstLevelFilter::apply(std::vector<glm::vec3>& values) const {
  const std::vector<glm::vec3> src = values;
  const std::ptrdiff_t W = width_;
  tbb::parallel_for(std::size_t(0), texel_.size(), [&](std::size_t k) {
    const std::ptrdiff_t i = texel_[k];
    glm::vec3 sum(0.0f);
    int total = 0;
    for (int t = 0; t < 25; ++t) {
      const int w = weight_[k][std::size_t(t)];
      if (w == 0) continue;
      sum += float(w) * src[std::size_t(i + (t / 5 - 2) * W + (t % 5 - 2))];
      total += w;
    }
    if (total > 0) values[std::size_t(i)] = sum / float(total);
  });
}

namespace {

constexpr int kDenoiseLevels = 3;

// One level's step of the guided blend: `value` moves toward the level's `smooth` in the share that
// minimises the expected error of the mix, given the noise of each (noise2, smooth2: luminance variances)
// and the level's bias² (what it would move the texel by beyond both noises, averaged over a small
// neighbourhood); value keeps the rest of its noise for the next level.
void blend_level(const Page& page, const FilterGuide& guide, float texel_size, const std::vector<glm::vec3>& smooth,
                 const std::vector<float>& smooth2, std::vector<glm::vec3>& value, std::vector<float>& noise2) {
  std::vector<glm::vec3> moved(value.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (page.state[i] != TexelState::valid) continue;
    const float d = luminance(smooth[i]) - luminance(value[i]);
    moved[i] = glm::vec3(d * d, noise2[i], smooth2[i]);
  }
  filter_level(guide, texel_size, moved, 0);
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (page.state[i] != TexelState::valid) continue;
    const float bias2 = std::max(0.0f, moved[i].x - moved[i].y - moved[i].z);
    const float total = noise2[i] + smooth2[i] + bias2;
    const float take = total > 0.0f ? noise2[i] / total : 1.0f;
    value[i] += take * (smooth[i] - value[i]);
    noise2[i] = (1.0f - take) * (1.0f - take) * noise2[i] + take * take * smooth2[i];
  }
}

// Puts the denoised sum of sky and bounce light back into the page's layers, each scaled as the sum was.
void split_denoised(Page& page, const std::vector<glm::vec3>& raw, const std::vector<glm::vec3>& value) {
  const bool has_sky = page.sky.size() == page.indirect.size();
  for (std::size_t i = 0; i < page.irradiance.size(); ++i) {
    if (page.state[i] != TexelState::valid) continue;
    if (!has_sky) {
      page.indirect[i] = value[i];
    } else {
      for (int c = 0; c < 3; ++c) {
        const float scale = raw[i][c] > 0.0f ? value[i][c] / raw[i][c] : 0.0f;
        const float sky = page.sky[i][c] * scale;
        page.direct[i][c] += sky - page.sky[i][c];
        page.indirect[i][c] = raw[i][c] > 0.0f ? page.indirect[i][c] * scale : value[i][c];
        page.sky[i][c] = sky;
      }
    }
    page.irradiance[i] = page.direct[i] + page.indirect[i];
  }
}

}  // namespace

void denoise_indirect(Page& page, float texel_size, bool guided) {
  // The environment's light and the bounce light come back on the same rays (a ray that escapes brings
  // sky, one that hits brings bounce), so their noise is anti-correlated: their sum is what the filter
  // smooths.
  std::vector<glm::vec3> raw = page.indirect;
  if (page.sky.size() == raw.size())
    for (std::size_t i = 0; i < raw.size(); ++i) raw[i] += page.sky[i];
  guided = guided && page.indirect_noise.size() == raw.size();
  std::vector<float> noise2(raw.size(), 0.0f);
  if (guided)
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const float se = page.indirect_noise[i] * luminance(page.irradiance[i]);
      noise2[i] = se * se;
    }
  const FilterGuide guide(page);
  std::vector<glm::vec3> value = raw, smooth = raw;
  std::vector<float> smooth2 = noise2;  // of smooth, as if the texels' noise were independent
  for (int level = 0; level < kDenoiseLevels; ++level) {
    filter_level(guide, texel_size, smooth, level, &smooth2);
    if (guided)
      blend_level(page, guide, texel_size, smooth, smooth2, value, noise2);
    else
      value = smooth;
  }
  split_denoised(page, raw, value);
}

}  // namespace kiln::bake::detail
