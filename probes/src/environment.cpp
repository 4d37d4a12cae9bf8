// Equirectangular environment maps: loading (.exr through kiln/core/exr.h, other formats through
// kiln/core/image_io.h) and the direction mapping of docs/formats.md.
#include "kiln/probes/environment.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "kiln/core/exr.h"
#include "kiln/core/image_io.h"

namespace kiln::probes {

namespace {

bool is_exr(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr";
}

// An OpenEXR map as interleaved floats: R, G, B, or Y alone for a grey map.
Result<image_io::Image> read_exr_map(const std::filesystem::path& path) {
  auto info = exr::read_info(path);
  if (!info) return info.error();
  std::vector<std::string> names;
  if (info->has("R") && info->has("G") && info->has("B")) {
    names = {"R", "G", "B"};
  } else if (info->has("Y")) {
    names = {"Y"};
  } else {
    return bad_input(path.string(), "has neither R, G, B nor Y channels");
  }
  auto planes = exr::read(path, names);
  if (!planes) return planes.error();
  image_io::Image image;
  image.width = planes->width;
  image.height = planes->height;
  image.channels = int(names.size());
  const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
  image.pixels.resize(n * names.size());
  for (std::size_t c = 0; c < names.size(); ++c)
    for (std::size_t i = 0; i < n; ++i) image.pixels[i * names.size() + c] = planes->channels[c].values[i];
  return image;
}

}  // namespace

Result<EquirectMap> load_equirect(const std::filesystem::path& path, std::size_t* bad_texels) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return bad_input(file, "no such file");
  auto image = is_exr(path) ? read_exr_map(path) : image_io::read_file(path);
  if (!image) return image.error();
  if (image->width < 2) {
    return bad_input(file,
                     "implausible image size " + std::to_string(image->width) + "x" + std::to_string(image->height));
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
  return glm::vec3(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                   float(-std::sin(theta) * std::cos(phi)));
}

glm::vec3 texel_direction(const EquirectMap& map, int x, int y) {
  return equirect_to_direction(glm::vec2((x + 0.5f) / float(map.width), (y + 0.5f) / float(map.height)));
}

double texel_solid_angle(const EquirectMap& map, int y) {
  const double t0 = M_PI * double(y) / map.height, t1 = M_PI * double(y + 1) / map.height;
  return (2.0 * M_PI / map.width) * (std::cos(t0) - std::cos(t1));
}

}  // namespace kiln::probes
