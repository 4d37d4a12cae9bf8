// Lightmap pages as OpenEXR files: half float, ZIP, E in RGB and the direct/indirect/ao/state layers.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kiln/bake/bake.h"
#include "kiln/core/exr.h"

namespace kiln::bake {

namespace {

// Half's largest finite value; brighter texels are clamped rather than turned into infinity.
constexpr float kHalfMax = 65504.0f;

}  // namespace

// --directional: sh writes each channel's moment m_c as shR, shG, shB (X, Y, Z: world space); dominant
// writes the luminance's, Σ w_c E_c m_c / Σ w_c E_c, as dominant.X, Y, Z (directional.h).
template <class Add>
void add_directional_layers(const Page& page, Directional directional, Add& add) {
  if (page.direction.size() != page.irradiance.size() || directional == Directional::none) return;
  const char* xyz[3] = {"X", "Y", "Z"};
  if (directional == Directional::sh) {
    const char* layer[3] = {"shR.", "shG.", "shB."};
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a)
        add(std::string(layer[c]) + xyz[a], [&, c, a](std::size_t i) { return page.direction[i][c][a]; });
    return;
  }
  const glm::vec3 w(0.2126f, 0.7152f, 0.0722f);
  for (int a = 0; a < 3; ++a)
    add(std::string("dominant.") + xyz[a], [&, a](std::size_t i) {
      const glm::vec3 e = w * page.irradiance[i];
      const float sum = e.r + e.g + e.b;
      return sum > 0.0f ? (e.r * page.direction[i][0][a] + e.g * page.direction[i][1][a] + e.b * page.direction[i][2][a]) / sum
                        : 0.0f;
    });
}

Result<void> write_lightmap_exr(const Page& page, const std::filesystem::path& path, Directional directional) {
  const std::size_t n = std::size_t(page.width) * page.height;
  if (page.width <= 0 || page.height <= 0 || page.irradiance.size() != n)
    return Error{ErrorCode::internal, path.string() + ": page has no texels"};
  exr::Image image;
  image.width = page.width;
  image.height = page.height;
  std::size_t non_finite = 0;
  auto add = [&](const std::string& name, auto get) {
    exr::Channel l{name, std::vector<float>(n)};
    for (std::size_t i = 0; i < n; ++i) {
      float v = get(i);
      if (!std::isfinite(v)) {
        ++non_finite;
        v = 0.0f;
      }
      l.values[i] = std::clamp(v, name.rfind("sh", 0) == 0 || name.rfind("dominant", 0) == 0 ? -1.0f : 0.0f, kHalfMax);
    }
    image.channels.push_back(std::move(l));
  };
  const char* rgb[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) add(rgb[c], [&](std::size_t i) { return page.irradiance[i][c]; });
  if (page.direct.size() == n)
    for (int c = 0; c < 3; ++c) add(std::string("direct.") + rgb[c], [&](std::size_t i) { return page.direct[i][c]; });
  if (page.indirect.size() == n)
    for (int c = 0; c < 3; ++c)
      add(std::string("indirect.") + rgb[c], [&](std::size_t i) { return page.indirect[i][c]; });
  if (page.ao.size() == n) add("ao.Y", [&](std::size_t i) { return page.ao[i]; });
  const char* rgba[4] = {"R", "G", "B", "A"};
  if (page.shadowmask.size() == n)
    for (int c = 0; c < 4; ++c)
      add(std::string("shadowmask.") + rgba[c], [&](std::size_t i) { return page.shadowmask[i][c]; });
  add_directional_layers(page, directional, add);
  // The texel states (0 empty, 1 valid, 2 invalid: inside geometry, 3 dilated padding) as small integers,
  // exact in half: the runtime's debug view paints invalid texels red from it.
  if (page.state.size() == n) add("state.Y", [&](std::size_t i) { return float(page.state[i]); });

  if (auto r = exr::write(path, image, exr::PixelType::half, exr::Compression::zip); !r) return r.error();
  if (non_finite > 0)
    return Error{ErrorCode::internal, path.string() + ": " + std::to_string(non_finite) + " non-finite texel values"};
  return {};
}

Result<void> write_debug_exr(const Page& page, const std::filesystem::path& path) {
  const std::size_t n = std::size_t(page.width) * page.height;
  exr::Image image;
  image.width = page.width;
  image.height = page.height;
  auto add = [&](const std::string& name, std::size_t size, auto get) {
    if (size != n) return;
    exr::Channel l{name, std::vector<float>(n)};
    for (std::size_t i = 0; i < n; ++i) l.values[i] = get(i);
    image.channels.push_back(std::move(l));
  };
  const char* rgb[3] = {"R", "G", "B"};
  const char* xyz[3] = {"X", "Y", "Z"};
  for (int c = 0; c < 3; ++c) {
    add(rgb[c], page.irradiance.size(), [&](std::size_t i) { return page.irradiance[i][c]; });
    add(std::string("direct.") + rgb[c], page.direct.size(), [&](std::size_t i) { return page.direct[i][c]; });
    add(std::string("indirect.") + rgb[c], page.indirect.size(), [&](std::size_t i) { return page.indirect[i][c]; });
    add(std::string("position.") + xyz[c], page.position.size(), [&](std::size_t i) { return page.position[i][c]; });
    add(std::string("normal.") + xyz[c], page.normal.size(), [&](std::size_t i) { return page.normal[i][c]; });
  }
  add("ao.Y", page.ao.size(), [&](std::size_t i) { return page.ao[i]; });
  add("state.Y", page.state.size(), [&](std::size_t i) { return float(page.state[i]); });
  add("chart.Y", page.chart.size(), [&](std::size_t i) { return float(page.chart[i]); });
  add("noise.Y", page.noise.size(), [&](std::size_t i) { return page.noise[i]; });
  add("samples.Y", page.samples.size(), [&](std::size_t i) { return page.samples[i]; });
  return exr::write(path, image, exr::PixelType::float32, exr::Compression::zip);
}

}  // namespace kiln::bake
