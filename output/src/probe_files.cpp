// The files of one light probe (probe_files.h).
#include "kiln/output/probe_files.h"

#include "kiln/probes/dfg.h"
#include "kiln/probes/io.h"
#include "kiln/probes/irradiance.h"
#include "kiln/probes/sh.h"
#include "kiln/probes/specular.h"

namespace kiln::output {

Result<nlohmann::json> write_probe(const StagedDirectory& out, const std::string& prefix, int index,
                                   const probes::EquirectMap& map, const probes::CubeMap& cube,
                                   const ProbeFileOptions& options) {
  const probes::SH9 raw = probes::project(map);
  const double ringing = probes::min_irradiance_luminance(raw);
  const double lambda = options.sh_window == "auto" ? probes::deringing_lambda(raw) : 0.0;
  const probes::SH9 sh = probes::window(raw, lambda);
  nlohmann::json entry = {{"valid", true}};
  entry["sh"] = nlohmann::json::array();
  for (const auto& c : sh.c) entry["sh"].push_back({c.x, c.y, c.z});
  entry["sh_ringing"] = ringing;  // min luminance of the unwindowed irradiance: < 0 means a source rang
  entry["sh_window_lambda"] = lambda;
  entry["sh_ringing_after_window"] = probes::min_irradiance_luminance(sh);
  if (options.sh_only) return entry;

  const std::string id = std::to_string(index);
  const probes::CubeMap irr =
      options.irradiance_method == "sh"
          ? probes::irradiance_cube_sh(sh, options.irradiance_size)
          : probes::irradiance_cube_mc(map, options.irradiance_size, options.irradiance_samples);
  const std::string irr_name = "irradiance-" + id + ".exr";
  if (auto r = probes::write_cube_exr(irr, out.staged(prefix + irr_name)); !r) return r.error();
  entry["irradiance"] = irr_name;
  if (options.specular) {
    probes::SpecularOptions so;
    so.samples = options.specular_samples;
    so.filtered = options.filtered;
    const auto levels = probes::prefilter_specular(cube, so);
    entry["specular"] = nlohmann::json::array();
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const std::string name = "specular-" + id + "-" + std::to_string(k) + ".exr";
      if (auto r = probes::write_cube_exr(levels[k], out.staged(prefix + name)); !r) return r.error();
      entry["specular"].push_back(name);
    }
  }
  return entry;
}

Result<void> write_dfg(const StagedDirectory& out, const std::string& prefix, int size, nlohmann::json& manifest) {
  const probes::DfgLut dfg = probes::compute_dfg(size, size);
  if (auto r = probes::write_dfg_exr(dfg, out.staged(prefix + "dfg.exr")); !r) return r.error();
  manifest["dfg"] = {{"file", "dfg.exr"},
                     {"width", dfg.width},
                     {"height", dfg.height},
                     {"channels", "R = scale, G = bias: specular = prefiltered x (F0 R + G)"}};
  return {};
}

}  // namespace kiln::output
