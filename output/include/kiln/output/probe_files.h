// The files of one light probe (docs/formats.md "Probe files"), shared by `kiln probes` and `kiln bake --probes`.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "kiln/core/result.h"
#include "kiln/output/files.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"

namespace kiln::output {

struct ProbeFileOptions {
  int specular_samples = 1024;
  bool filtered = true;                  // filtered importance sampling
  std::string irradiance_method = "sh";  // cmgen's choice: robust under suns (bench/probes)
  int irradiance_size = 32;
  int irradiance_samples = 1024;
  std::string sh_window = "none";  // none | auto
  bool sh_only = false;
  bool specular = true;  // false: no specular levels for this probe
};

// SH9 (and its ringing), irradiance-<i>.exr and specular-<i>-<k>.exr under `prefix` in the staged
// directory, from the probe's radiance as an equirect map and as a cube (level 0 of the specular chain).
// Returns the probe's probes.json entry without its position.
Result<nlohmann::json> write_probe(const StagedDirectory& out, const std::string& prefix, int index,
                                   const probes::EquirectMap& map, const probes::CubeMap& cube,
                                   const ProbeFileOptions& options);

// dfg.exr under `prefix` (Karis's split-sum table, `size` × `size`), described in manifest["dfg"].
Result<void> write_dfg(const StagedDirectory& out, const std::string& prefix, int size, nlohmann::json& manifest);

}  // namespace kiln::output
