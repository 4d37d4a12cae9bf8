// The lightmap files of one page in the encodings `--format` asks for (docs/formats.md): the EXR with its
// layers always, then RGBM/RGBD PNGs and KTX2 textures, each measured against the baked values.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kiln/bake/bake.h"
#include "kiln/core/result.h"
#include "kiln/encode/ktx2.h"
#include "kiln/output/files.h"
#include "kiln/scene/save.h"

namespace kiln::output {

struct LightmapFormats {
  std::vector<std::string> order;  // as given: "exr", "rgbm", "rgbd", "ktx2"; the first is the glb's file
  encode::Ktx2Format ktx2 = encode::Ktx2Format::rgba16f;
  bool mips = false;
  bool embed = false;
  bake::Directional directional = bake::Directional::none;  // the EXR's directional layers
};

// `--format` (comma-separated), `--ktx2-format`, `--mips`, `--embed`. Errors: ErrorCode::usage.
Result<LightmapFormats> parse_formats(const std::string& format, const std::string& ktx2, bool mips, bool embed);

struct PageFiles {
  nlohmann::json entry;         // bake.json's pages[p]: file, width, height, encodings with their errors
  scene::PageLightmap glb;      // what scene.glb says of the page
};

// Writes lightmap-<p>.exr and the other encodings of page `p` into the staging folder.
Result<PageFiles> write_page_files(const bake::Page& page, int p, const LightmapFormats& formats,
                                   const StagedDirectory& staged);

}  // namespace kiln::output
