// Stage 1: weld positions and find triangle adjacency with an OpenMesh halfedge mesh.
//
// Positions closer than the tolerance merge (a grid of cells twice the tolerance wide, searching the 8
// cells that the tolerance box around each point meets, so no pair is missed at a cell border). Faces
// OpenMesh refuses — complex edges where three or more triangles meet, duplicate faces, inconsistent
// winding — are added on their own copies of their vertices, so they become charts of their own borders
// instead of breaking the mesh.
#include <cmath>
#include <mutex>

#include <tbb/parallel_for.h>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

struct Traits : OpenMesh::DefaultTraits {};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

struct CellHash {
  std::size_t operator()(const glm::i64vec3& c) const {
    return std::size_t(c.x * 73856093LL ^ c.y * 19349663LL ^ c.z * 83492791LL);
  }
};

// Welds the positions into `positions`; per input vertex, its welded vertex.
std::vector<std::uint32_t> weld_positions(std::span<const glm::vec3> input, double tolerance,
                                          std::vector<glm::dvec3>& positions) {
  std::vector<std::uint32_t> weld_of(input.size(), kNone);
  // The grid: an open-addressing table of the cells that hold welded vertices, each cell's vertices
  // chained in the order they were made (the first within the tolerance wins, cells in a fixed order).
  // Cells are twice the tolerance wide: what lies within it of a point is in the 2 × 2 × 2 cells that
  // the box of half-width tolerance around the point meets.
  const double cell = tolerance > 0.0 ? 2.0 * tolerance : 1e-12;
  std::size_t capacity = 16;
  while (capacity < 2 * input.size()) capacity *= 2;
  struct Cell {
    glm::i64vec3 key;
    std::uint32_t first = kNone, last = kNone;
  };
  std::vector<Cell> table(capacity);
  std::vector<std::uint32_t> next;  // per welded vertex: the next one of its cell
  auto slot = [&](const glm::i64vec3& c) {
    std::size_t i = CellHash{}(c) & (capacity - 1);
    while (table[i].first != kNone && table[i].key != c) i = (i + 1) & (capacity - 1);
    return i;
  };
  for (std::uint32_t i = 0; i < input.size(); ++i) {
    glm::dvec3 p(input[i]);
    auto cell_of = [&](const glm::dvec3& q) {
      return glm::i64vec3(std::floor(q.x / cell), std::floor(q.y / cell), std::floor(q.z / cell));
    };
    const glm::i64vec3 c = cell_of(p), lo = cell_of(p - tolerance), hi = cell_of(p + tolerance);
    std::uint32_t found = kNone;
    for (auto z = lo.z; z <= hi.z && found == kNone; ++z)
      for (auto y = lo.y; y <= hi.y && found == kNone; ++y)
        for (auto x = lo.x; x <= hi.x && found == kNone; ++x) {
          for (std::uint32_t w = table[slot({x, y, z})].first; w != kNone; w = next[w]) {
            if (glm::length(positions[w] - p) <= tolerance) {
              found = w;
              break;
            }
          }
        }
    if (found == kNone) {
      found = std::uint32_t(positions.size());
      positions.push_back(p);
      next.push_back(kNone);
      Cell& home = table[slot(c)];
      if (home.first == kNone) {
        home.key = c, home.first = found;
      } else {
        next[home.last] = found;
      }
      home.last = found;
    }
    weld_of[i] = found;
  }
  return weld_of;
}

// Each triangle's welded vertices, unit normal and area; degenerate ones marked.
void weld_triangles(const MeshInput& input, const std::vector<std::uint32_t>& weld_of, WeldedMesh& out) {
  const std::size_t nt = input.indices.size() / 3;
  out.tris.resize(nt);
  out.normal.assign(nt, glm::dvec3(0.0));
  out.area.assign(nt, 0.0);
  out.degenerate.assign(nt, 0);
  out.neighbour.assign(nt, {kNone, kNone, kNone});
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& p : out.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double diag = out.positions.empty() ? 0.0 : glm::length(hi - lo);
  const double min_area = 1e-14 * diag * diag;
  for (std::size_t t = 0; t < nt; ++t) {
    auto& tri = out.tris[t];
    for (int c = 0; c < 3; ++c) tri[c] = weld_of[input.indices[3 * t + c]];
    glm::dvec3 n =
        glm::cross(out.positions[tri[1]] - out.positions[tri[0]], out.positions[tri[2]] - out.positions[tri[0]]);
    double len = glm::length(n);
    out.area[t] = 0.5 * len;
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || !(out.area[t] > min_area)) {
      out.degenerate[t] = 1;
      out.area[t] = 0.0;
    } else {
      out.normal[t] = n / len;
    }
  }
}

// Neighbours across the soft edges, from OpenMesh's halfedges.
void find_neighbours(WeldedMesh& out, double hard_angle) {
  const std::size_t nt = out.tris.size();
  TriMesh mesh;
  mesh.reserve(out.positions.size(), 3 * nt / 2 + 3, nt);
  std::vector<TriMesh::VertexHandle> vh(out.positions.size());
  for (std::size_t v = 0; v < out.positions.size(); ++v) {
    const auto& p = out.positions[v];
    vh[v] = mesh.add_vertex(TriMesh::Point(float(p.x), float(p.y), float(p.z)));
  }
  std::vector<std::uint32_t> tri_of_face;
  tri_of_face.reserve(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    if (out.degenerate[t]) continue;
    const auto& tri = out.tris[t];
    auto f = mesh.add_face(vh[tri[0]], vh[tri[1]], vh[tri[2]]);
    if (!f.is_valid()) {
      // Refused: give the face its own vertices; it has no neighbours.
      // Copies: add_vertex may reallocate the point array that mesh.point() refers into.
      const TriMesh::Point pa = mesh.point(vh[tri[0]]), pb = mesh.point(vh[tri[1]]), pc = mesh.point(vh[tri[2]]);
      auto a = mesh.add_vertex(pa);
      auto b = mesh.add_vertex(pb);
      auto c = mesh.add_vertex(pc);
      f = mesh.add_face(a, b, c);
    }
    if (f.is_valid()) {
      if (std::size_t(f.idx()) >= tri_of_face.size()) tri_of_face.resize(f.idx() + 1, kNone);
      tri_of_face[f.idx()] = std::uint32_t(t);
    }
  }
  const double cos_hard = std::cos(hard_angle);
  for (auto f : mesh.faces()) {
    std::uint32_t t = tri_of_face[f.idx()];
    if (t == kNone) continue;
    for (auto h : mesh.fh_range(f)) {
      auto opp = mesh.opposite_halfedge_handle(h);
      if (mesh.is_boundary(opp)) continue;
      std::uint32_t u = tri_of_face[mesh.face_handle(opp).idx()];
      if (u == kNone) continue;
      // Which edge of t is this halfedge? It runs from corner e to corner e+1 of the welded triangle.
      std::uint32_t from = std::uint32_t(mesh.from_vertex_handle(h).idx());
      std::uint32_t to = std::uint32_t(mesh.to_vertex_handle(h).idx());
      const auto& tri = out.tris[t];
      for (int e = 0; e < 3; ++e) {
        if (tri[e] == from && tri[(e + 1) % 3] == to) {
          if (glm::dot(out.normal[t], out.normal[u]) >= cos_hard) out.neighbour[t][e] = u;
        }
      }
    }
  }
}

}  // namespace

WeldedMesh weld(const MeshInput& input, double tolerance, double hard_angle) {
  // OpenMesh reports refused faces on its error stream; kiln handles them, so keep stderr clean. Its
  // omerr()/omlog() connect std::cerr/clog on first use without a lock, and weld() runs on several threads
  // at once: two first calls racing leak a stream target. Silence them once.
  static std::once_flag silenced;
  std::call_once(silenced, [] {
    omerr().disable();
    omlog().disable();
  });
  WeldedMesh out;
  const std::vector<std::uint32_t> weld_of = weld_positions(input.positions, tolerance, out.positions);
  weld_triangles(input, weld_of, out);
  find_neighbours(out, hard_angle);
  return out;
}

std::vector<WeldedMesh> weld_meshes(std::span<const MeshInput> meshes, const AtlasOptions& options) {
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& m : meshes)
    for (const auto& p : m.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double diag = lo.x <= hi.x ? glm::length(hi - lo) : 1.0;
  const double hard = double(options.hard_angle_degrees) * M_PI / 180.0;
  std::vector<WeldedMesh> welded(meshes.size());
  tbb::parallel_for(std::size_t(0), meshes.size(),
                    [&](std::size_t m) { welded[m] = weld(meshes[m], double(options.weld_tolerance) * diag, hard); });
  return welded;
}

}  // namespace kiln::atlas::detail
