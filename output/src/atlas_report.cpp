// The atlas report (atlas_report.h).
#include "kiln/output/atlas_report.h"

#include <nlohmann/json.hpp>

namespace kiln::output {

nlohmann::json atlas_report(const atlas::Atlas& a, const std::string& packer, const scene::Scene& s,
                            const std::vector<std::size_t>& instance_of_mesh, double total_seconds) {
  const auto& st = a.stats;
  nlohmann::json j;
  j["scene"] = s.path.string();
  j["packer"] = packer;
  j["padding"] = a.padding;
  j["charts"] = st.charts;
  j["planar_charts"] = st.planar_charts;
  j["lscm_charts"] = st.lscm_charts;
  j["splits"] = st.splits;
  j["packs"] = st.packs;
  j["pages"] = a.pages;
  j["width"] = a.width;
  j["height"] = a.height;
  j["texel_density"] = a.texel_density;
  j["utilization"] = st.utilization;
  j["stretch"] = {{"l2", st.stretch_l2}, {"linf", st.stretch_linf}};
  j["overlaps"] = st.overlaps;
  j["padding_violations"] = st.padding_violations;
  j["flipped_triangles"] = st.flipped_triangles;
  j["warnings"] = a.warnings;
  j["seconds"] = {{"weld", st.seconds_weld}, {"segment", st.seconds_segment}, {"parameterize", st.seconds_unfold},
                  {"pack", st.seconds_pack}, {"atlas", st.seconds_atlas},     {"total", total_seconds}};
  std::vector<std::size_t> charts_per_mesh(a.meshes.size(), 0);
  for (const auto& c : a.charts) ++charts_per_mesh[c.mesh];
  j["instances"] = nlohmann::json::array();
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    j["instances"].push_back({{"name", s.instances[instance_of_mesh[m]].name},
                              {"charts", charts_per_mesh[m]},
                              {"page", a.meshes[m].page},
                              {"texel_density", a.meshes[m].texel_density}});
  }
  return j;
}

}  // namespace kiln::output
