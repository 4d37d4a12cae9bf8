// Probe files through OpenImageIO (io.h; kiln/core/image_io.h's plugin).
#include "kiln/probes/io.h"

#include <algorithm>

#include "kiln/core/image_io.h"

namespace kiln::probes {

namespace {

Result<void> write_rgb(const std::filesystem::path& path, int width, int height, const std::vector<float>& rgb,
                       image_io::Type type) {
  auto r = image_io::write_file(path, width, height, 3, rgb.data(), type, "zip");
  if (!r && r.error().code != ErrorCode::internal) return Error{ErrorCode::io, path.string() + ": " + r.error().message};
  return r;
}

}  // namespace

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
  return write_rgb(path, n, 6 * n, rgb, image_io::Type::half);
}

Result<void> write_dfg_exr(const DfgLut& lut, const std::filesystem::path& path) {
  std::vector<float> rgb(std::size_t(lut.width) * lut.height * 3, 0.0f);
  for (std::size_t i = 0; i < lut.texels.size(); ++i) {
    rgb[3 * i] = lut.texels[i].x;
    rgb[3 * i + 1] = lut.texels[i].y;
  }
  return write_rgb(path, lut.width, lut.height, rgb, image_io::Type::float32);
}

Result<CubeMap> read_cube_exr(const std::filesystem::path& path) {
  auto image = image_io::read_file(path);
  if (!image) {
    const Error& e = image.error();
    return e.code == ErrorCode::bad_input ? bad_input(path.string(), e.message) : e;
  }
  if (image->height != 6 * image->width || image->channels < 3) return bad_input(path.string(), "not a 1:6 cube image");
  const std::vector<float>& pixels = image->pixels;
  const int nch = image->channels;
  CubeMap cube = make_cube(image->width);
  const int n = image->width;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const std::size_t i = (std::size_t(f * n + y) * n + x) * nch;
        cube.at(f, x, y) = {pixels[i], pixels[i + 1], pixels[i + 2]};
      }
  return cube;
}

}  // namespace kiln::probes
