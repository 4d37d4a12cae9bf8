// kiln/probes/io.h — probe files as docs/formats.md "Probe files" lays them out.
#pragma once

#include <filesystem>

#include "kiln/core/result.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/dfg.h"

namespace kiln::probes {

// A cube as one OpenEXR image, RGB half float: the six faces stacked top to bottom (+X, −X, +Y, −Y, +Z,
// −Z), each size × size, so the image is size × 6·size.
Result<void> write_cube_exr(const CubeMap& cube, const std::filesystem::path& path);

// The split-sum table as OpenEXR, 32-bit float: R = scale, G = bias, B = 0; column i ↦ n·v = (i + 0.5)/W,
// row j from the top ↦ perceptual roughness (j + 0.5)/H.
Result<void> write_dfg_exr(const DfgLut& lut, const std::filesystem::path& path);

// Reads a cube written by write_cube_exr back (tests, the runtime).
Result<CubeMap> read_cube_exr(const std::filesystem::path& path);

}  // namespace kiln::probes
