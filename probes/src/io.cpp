// Probe files as OpenEXR (io.h), through kiln/core/exr.h.
#include "kiln/probes/io.h"

#include <algorithm>
#include <cmath>

#include "kiln/core/exr.h"

namespace kiln::probes {

Result<void> write_cube_exr(const CubeMap& cube, const std::filesystem::path& path) {
  const int n = cube.size;
  std::vector<float> rgb(std::size_t(n) * 6 * n * 3);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const glm::vec3 v = cube.at(f, x, y);
        const std::size_t i = (std::size_t(f * n + y) * n + x) * 3;
        for (int c = 0; c < 3; ++c) rgb[i + c] = std::isfinite(v[c]) ? std::clamp(v[c], 0.0f, 65504.0f) : 0.0f;
      }
  return exr::write_rgb(path, n, 6 * n, rgb, exr::PixelType::half, exr::Compression::zip);
}

Result<void> write_dfg_exr(const DfgLut& lut, const std::filesystem::path& path) {
  std::vector<float> rgb(std::size_t(lut.width) * lut.height * 3, 0.0f);
  for (std::size_t i = 0; i < lut.texels.size(); ++i) {
    rgb[3 * i] = lut.texels[i].x;
    rgb[3 * i + 1] = lut.texels[i].y;
  }
  return exr::write_rgb(path, lut.width, lut.height, rgb, exr::PixelType::float32, exr::Compression::zip);
}

Result<CubeMap> read_cube_exr(const std::filesystem::path& path) {
  auto image = exr::read(path, {"R", "G", "B"});
  if (!image) return image.error();
  if (image->height != 6 * image->width) return bad_input(path.string(), "not a 1:6 cube image");
  const int n = image->width;
  CubeMap cube = make_cube(n);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const std::size_t i = std::size_t(f * n + y) * n + x;
        cube.at(f, x, y) = {image->channels[0].values[i], image->channels[1].values[i], image->channels[2].values[i]};
      }
  return cube;
}

}  // namespace kiln::probes
