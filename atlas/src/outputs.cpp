// The atlas's outputs from the packed charts: per chart its record, per mesh its new vertices (seams
// split vertices: one output vertex per chart and input vertex), page UVs and chart ids.
#include <tbb/parallel_for.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {

// The page UVs of one mesh's charts: per face corner, and per welded vertex in a chart (what a
// degenerate triangle, which is in no chart, collapses onto).
struct MeshUvs {
  std::vector<std::uint32_t> face_chart;  // per triangle, kNone when in no chart
  std::vector<glm::dvec2> corner, welded;
};

MeshUvs mesh_uvs(const WeldedMesh& w, const std::vector<std::size_t>& charts_of_mesh, const ChartSet& charts,
                 const PagePacking& packing, const glm::dvec2& page_size) {
  const std::size_t nt = w.tris.size();
  MeshUvs out{std::vector<std::uint32_t>(nt, kNone), std::vector<glm::dvec2>(nt * 3),
              std::vector<glm::dvec2>(w.positions.size(), glm::dvec2(-1.0))};
  for (std::size_t c : charts_of_mesh) {
    const UnfoldedChart& uc = charts.charts[c];
    const Footprint& fp = packing.footprints[c];
    const glm::dvec2 origin(packing.placement[c].x, packing.placement[c].y);
    for (std::size_t v = 0; v < uc.vertices.size(); ++v)
      if (out.welded[uc.vertices[v]].x < 0.0) out.welded[uc.vertices[v]] = (origin + fp.uv[v]) / page_size;
    for (std::size_t i = 0; i < uc.faces.size(); ++i) {
      const std::uint32_t f = uc.faces[i];
      out.face_chart[f] = std::uint32_t(c);
      for (int k = 0; k < 3; ++k) out.corner[3 * f + k] = (origin + fp.uv[std::size_t(uc.corners[i][k])]) / page_size;
    }
  }
  return out;
}

// Output vertices: one per (chart, input vertex), in order of first use; those of one input vertex are
// chained (a vertex lies in a chart or a few).
void mesh_vertices(const MeshInput& input, const WeldedMesh& w, const MeshUvs& uvs, MeshAtlas& out) {
  const std::size_t nt = w.tris.size();
  out.indices.resize(nt * 3);
  out.chart.assign(nt, kNone);
  std::vector<std::uint32_t> first_of(input.positions.size(), kNone), next_of, vertex_chart;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t c = uvs.face_chart[t];
    out.chart[t] = c;
    glm::dvec2 point(0.0);  // a degenerate triangle collapses onto one UV that a chart already uses
    if (c == kNone) {
      for (int k = 0; k < 3; ++k)
        if (uvs.welded[w.tris[t][k]].x >= 0.0) {
          point = uvs.welded[w.tris[t][k]];
          break;
        }
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t vertex = input.indices[3 * t + k];
      std::uint32_t id = kNone;
      if (c != kNone)
        for (id = first_of[vertex]; id != kNone && vertex_chart[id] != c; id = next_of[id]) {
        }
      if (id == kNone) {
        id = std::uint32_t(out.vertex_ref.size());
        out.vertex_ref.push_back(vertex);
        out.uv.emplace_back(glm::vec2(c == kNone ? point : uvs.corner[3 * t + k]));
        vertex_chart.push_back(c);
        next_of.push_back(kNone);
        if (c != kNone) next_of[id] = first_of[vertex], first_of[vertex] = id;
      }
      out.indices[3 * t + k] = id;
    }
  }
}

}  // namespace

void write_outputs(Atlas& atlas, std::span<const MeshInput> meshes, const std::vector<WeldedMesh>& welded,
                   const ChartSet& charts, const PackedAtlas& packed) {
  const PagePacking& packing = packed.packing;
  atlas.width = packing.width;
  atlas.height = packing.height;
  atlas.pages = packing.pages;
  atlas.texel_density = packed.density;
  atlas.stats.splits = charts.splits;
  atlas.stats.packs = packed.packs;
  atlas.stats.charts = charts.charts.size();
  atlas.charts.resize(charts.charts.size());
  std::vector<std::vector<std::size_t>> charts_of_mesh(meshes.size());
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    const UnfoldedChart& uc = charts.charts[c];
    Chart& ch = atlas.charts[c];
    ch.mesh = uc.mesh;
    ch.page = packing.placement[c].page;
    ch.x = packing.placement[c].x;
    ch.y = packing.placement[c].y;
    ch.width = packing.footprints[c].width;
    ch.height = packing.footprints[c].height;
    ch.triangles = uc.faces.size();
    ch.area = uc.area;
    ch.projected = uc.projected;
    charts_of_mesh[std::size_t(uc.mesh)].push_back(c);
    (uc.projected ? atlas.stats.planar_charts : atlas.stats.lscm_charts) += 1;
  }
  atlas.meshes.resize(meshes.size());
  const glm::dvec2 page_size(atlas.width, atlas.height);
  tbb::parallel_for(std::size_t(0), meshes.size(), [&](std::size_t m) {
    MeshAtlas& out = atlas.meshes[m];
    out.page = charts_of_mesh[m].empty() ? 0 : atlas.charts[charts_of_mesh[m][0]].page;
    out.texel_density = packed.mesh_density[m];
    mesh_vertices(meshes[m], welded[m], mesh_uvs(welded[m], charts_of_mesh[m], charts, packing, page_size), out);
  });
}

}  // namespace kiln::atlas::detail
