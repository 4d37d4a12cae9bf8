// kiln/output/atlas_report.h — the quality figures of an atlas: atlas.json, and the "atlas" part of
// bake.json (docs/formats.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/scene/scene.h"

namespace kiln::output {

// `instance_of_mesh[m]` is the scene instance of atlas mesh m; `total_seconds` is the whole command's time.
nlohmann::json atlas_report(const atlas::Atlas& a, const std::string& packer, const scene::Scene& s,
                            const std::vector<std::size_t>& instance_of_mesh, double total_seconds);

}  // namespace kiln::output
