// LSCM through CGAL (Lévy, Petitjean, Ray, Maillot 2002, "Least squares conformal maps for automatic
// texture atlas generation"): CGAL's LSCM_parameterizer_3 pins two far border vertices and solves the
// conformal energy with Eigen's sparse least-squares solver. CGAL stays in this one file: it costs ~30 s
// and 1.4 GB to compile.
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "internal.h"

namespace kiln::atlas::detail {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SurfaceMesh::Vertex_index;
namespace SMP = CGAL::Surface_mesh_parameterization;
}  // namespace

bool lscm(const std::vector<glm::dvec3>& positions, const std::vector<std::array<int, 3>>& tris,
          std::vector<glm::dvec2>& uv) {
  SurfaceMesh sm;
  std::vector<VertexIndex> vertex(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    vertex[i] = sm.add_vertex(Kernel::Point_3(positions[i].x, positions[i].y, positions[i].z));
  }
  for (const auto& t : tris) {
    if (sm.add_face(vertex[t[0]], vertex[t[1]], vertex[t[2]]) == SurfaceMesh::null_face()) return false;
  }
  // Every vertex must be used, and the chart must have a border to pin.
  for (auto v : sm.vertices())
    if (sm.is_isolated(v)) return false;
  auto border = CGAL::Polygon_mesh_processing::longest_border(sm).first;
  if (border == SurfaceMesh::null_halfedge()) return false;

  auto uvmap = sm.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
  SMP::Error_code status = SMP::parameterize(sm, SMP::LSCM_parameterizer_3<SurfaceMesh>(), border, uvmap);
  if (status != SMP::OK) return false;
  uv.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const auto& p = uvmap[vertex[i]];
    uv[i] = glm::dvec2(p.x(), p.y());
    if (!std::isfinite(uv[i].x) || !std::isfinite(uv[i].y)) return false;
  }
  return true;
}

}  // namespace kiln::atlas::detail
