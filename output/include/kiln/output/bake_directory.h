// kiln/output/bake_directory.h — a whole bake, written as `kiln bake` writes it: scene.glb with TEXCOORD_1,
// lightmap-<page>.exr, preview-<page>.png, probes/, bake.json and the depfile (docs/formats.md).
//
// The files are staged in a hidden folder inside the directory and moved into place when every one is
// whole, bake.json last, so a failed or interrupted bake never leaves a manifest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "kiln/core/progress.h"
#include "kiln/core/result.h"
#include "kiln/output/bake_settings.h"

namespace kiln::output {

struct BakeRequest {
  std::filesystem::path scene;   // .gltf, .glb or .obj
  std::filesystem::path output;  // the bake directory (created if needed)
  BakeSettings settings;
  std::filesystem::path config;  // the bake config the settings came from, if any: an input of the depfile
  ProgressFn progress;           // stages "load", "atlas: ...", "bake: ...", "probes"; false cancels
};

struct BakeSummary {
  int pages = 0;
  std::size_t texels = 0;
  std::size_t invalid_texels = 0;
  std::size_t probes = 0;
  std::uint64_t rays = 0;
  double rays_per_second = 0.0;
  double seconds = 0.0;
  std::vector<std::string> warnings;  // of the scene, the atlas and the bake, as bake.json lists them
  std::vector<std::string> files;     // written, relative to the directory, bake.json last
};

// Loads the scene, builds its atlas, bakes its lightmaps and probes and writes the bake directory. Errors
// name the file (ErrorCode::bad_input) or the setting by its key (ErrorCode::usage); warnings also go to
// kiln::log as they arise.
Result<BakeSummary> bake_directory(const BakeRequest& request);

}  // namespace kiln::output
