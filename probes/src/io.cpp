// Probe files through OpenImageIO (io.h).
#include "kiln/probes/io.h"

#include <OpenImageIO/imageio.h>

namespace kiln::probes {

namespace {

Result<void> write_rgb(const std::filesystem::path& path, int width, int height, const std::vector<float>& rgb,
                       OIIO::TypeDesc type) {
  auto out = OIIO::ImageOutput::create(path.string());
  OIIO::ImageSpec spec(width, height, 3, type);
  spec.attribute("compression", "zip");
  if (!out || !out->open(path.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()) || !out->close())
    return Error{ErrorCode::io, path.string() + ": cannot write the image"};
  return {};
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
  return write_rgb(path, n, 6 * n, rgb, OIIO::TypeDesc::HALF);
}

Result<void> write_dfg_exr(const DfgLut& lut, const std::filesystem::path& path) {
  std::vector<float> rgb(std::size_t(lut.width) * lut.height * 3, 0.0f);
  for (std::size_t i = 0; i < lut.texels.size(); ++i) {
    rgb[3 * i] = lut.texels[i].x;
    rgb[3 * i + 1] = lut.texels[i].y;
  }
  return write_rgb(path, lut.width, lut.height, rgb, OIIO::TypeDesc::FLOAT);
}

Result<CubeMap> read_cube_exr(const std::filesystem::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return bad_input(path.string(), "cannot read the cube map");
  const auto& spec = in->spec();
  if (spec.height != 6 * spec.width || spec.nchannels < 3) return bad_input(path.string(), "not a 1:6 cube image");
  std::vector<float> rgb(std::size_t(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, rgb.data())) return bad_input(path.string(), "cannot read the pixels");
  CubeMap cube = make_cube(spec.width);
  const int n = spec.width;
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const std::size_t i = (std::size_t(f * n + y) * n + x) * 3;
        cube.at(f, x, y) = {rgb[i], rgb[i + 1], rgb[i + 2]};
      }
  return cube;
}

}  // namespace kiln::probes
