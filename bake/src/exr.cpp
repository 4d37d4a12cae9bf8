// Lightmap pages as OpenEXR files: half float, ZIP, E in RGB and the direct/indirect/ao/state layers.
#include <cmath>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include "kiln/bake/bake.h"

namespace kiln::bake {

namespace {

// Half's largest finite value; brighter texels are clamped rather than turned into infinity.
constexpr float kHalfMax = 65504.0f;

}  // namespace

Result<void> write_lightmap_exr(const Page& page, const std::filesystem::path& path) {
  const std::size_t n = std::size_t(page.width) * page.height;
  if (page.width <= 0 || page.height <= 0 || page.irradiance.size() != n)
    return Error{ErrorCode::internal, path.string() + ": page has no texels"};
  struct Layer {
    std::string name;
    std::vector<half> values;
  };
  std::vector<Layer> layers;
  std::size_t non_finite = 0;
  auto add = [&](const std::string& name, auto get) {
    Layer l{name, std::vector<half>(n)};
    for (std::size_t i = 0; i < n; ++i) {
      float v = get(i);
      if (!std::isfinite(v)) {
        ++non_finite;
        v = 0.0f;
      }
      l.values[i] = half(std::clamp(v, 0.0f, kHalfMax));
    }
    layers.push_back(std::move(l));
  };
  const char* rgb[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) add(rgb[c], [&](std::size_t i) { return page.irradiance[i][c]; });
  if (page.direct.size() == n)
    for (int c = 0; c < 3; ++c) add(std::string("direct.") + rgb[c], [&](std::size_t i) { return page.direct[i][c]; });
  if (page.indirect.size() == n)
    for (int c = 0; c < 3; ++c)
      add(std::string("indirect.") + rgb[c], [&](std::size_t i) { return page.indirect[i][c]; });
  if (page.ao.size() == n) add("ao.Y", [&](std::size_t i) { return page.ao[i]; });
  // The texel states (0 empty, 1 valid, 2 invalid: inside geometry, 3 dilated padding) as small integers,
  // exact in half: the runtime's debug view paints invalid texels red from it.
  if (page.state.size() == n) add("state.Y", [&](std::size_t i) { return float(page.state[i]); });

  try {
    Imf::Header header(page.width, page.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer fb;
    for (auto& l : layers) {
      header.channels().insert(l.name, Imf::Channel(Imf::HALF));
      fb.insert(l.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(l.values.data()), sizeof(half),
                                   sizeof(half) * std::size_t(page.width)));
    }
    Imf::OutputFile file(path.string().c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(page.height);
  } catch (const std::exception& e) {
    return Error{ErrorCode::io, path.string() + ": cannot write the lightmap: " + e.what()};
  }
  if (non_finite > 0)
    return Error{ErrorCode::internal, path.string() + ": " + std::to_string(non_finite) + " non-finite texel values"};
  return {};
}

}  // namespace kiln::bake
