// Equirectangular environment maps: loading through OpenImageIO (kiln/core/image_io.h's plugin) and the
// direction mapping of docs/formats.md.
#include "kiln/probes/environment.h"

#include <algorithm>
#include <cmath>

#include "kiln/core/image_io.h"

namespace kiln::probes {

Result<EquirectMap> load_equirect(const std::filesystem::path& path, std::size_t* bad_texels) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return bad_input(file, "no such file");
  auto image = image_io::read_file(path);
  if (!image) {
    const Error& e = image.error();
    return e.code == ErrorCode::bad_input ? bad_input(file, e.message) : e;
  }
  if (image->width < 2) {
    return bad_input(file, "implausible image size " + std::to_string(image->width) + "x" + std::to_string(image->height));
  }
  const int nch = image->channels;
  const std::vector<float>& pixels = image->pixels;
  EquirectMap map;
  map.width = image->width;
  map.height = image->height;
  map.radiance.resize(std::size_t(map.width) * map.height);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < map.radiance.size(); ++i) {
    const float* p = &pixels[i * nch];
    glm::vec3 v = nch >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(v[c]) || v[c] < 0.0f) {
        v[c] = 0.0f;  // never let a NaN or a negative radiance into a probe
        ++bad;
      }
    }
    map.radiance[i] = v;
  }
  if (bad_texels) *bad_texels = bad;
  return map;
}

EquirectMap constant_equirect(int width, int height, glm::vec3 radiance) {
  EquirectMap map;
  map.width = width;
  map.height = height;
  map.radiance.assign(std::size_t(width) * height, radiance);
  return map;
}

glm::vec2 direction_to_equirect(const glm::vec3& d) {
  const double u = 0.5 + std::atan2(double(d.x), -double(d.z)) / (2.0 * M_PI);
  const double v = std::acos(std::clamp(double(d.y), -1.0, 1.0)) / M_PI;
  return glm::vec2(float(u), float(v));
}

glm::vec3 equirect_to_direction(const glm::vec2& uv) {
  // Inverse of the above: φ = 2π (u − 0.5) with d.x = sin θ sin φ, d.z = −sin θ cos φ.
  const double phi = 2.0 * M_PI * (double(uv.x) - 0.5), theta = M_PI * double(uv.y);
  return glm::vec3(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)), float(-std::sin(theta) * std::cos(phi)));
}

glm::vec3 texel_direction(const EquirectMap& map, int x, int y) {
  return equirect_to_direction(glm::vec2((x + 0.5f) / float(map.width), (y + 0.5f) / float(map.height)));
}

double texel_solid_angle(const EquirectMap& map, int y) {
  const double t0 = M_PI * double(y) / map.height, t1 = M_PI * double(y + 1) / map.height;
  return (2.0 * M_PI / map.width) * (std::cos(t0) - std::cos(t1));
}

}  // namespace kiln::probes
