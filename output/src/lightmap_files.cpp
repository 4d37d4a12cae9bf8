// A page's lightmap files in every encoding asked for (lightmap_files.h).
#include "lightmap_files.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "kiln/core/image_io.h"
#include "kiln/encode/rgbm.h"

namespace kiln::output {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr float kHalfMax = 65504.0f;  // the EXR's largest value: brighter texels are clamped there

float lum(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// The baked E every encoding starts from, as the EXR clamps it: to half's range, non-finite values as 0.
std::vector<glm::vec3> baked_values(const bake::Page& page) {
  std::vector<glm::vec3> out(page.irradiance.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const float v = page.irradiance[i][k];
      out[i][k] = std::isfinite(v) ? std::clamp(v, 0.0f, kHalfMax) : 0.0f;
    }
  return out;
}

// The relative error of the decoded luminance against the baked one over the valid texels (median, p99, max),
// each texel's against max(its E, floor): below `floor` an encoding's error is absolute.
json error_against(const bake::Page& page, const std::vector<glm::vec3>& exr, const std::vector<glm::vec3>& decoded,
                   float floor) {
  std::vector<double> err;
  for (std::size_t i = 0; i < exr.size(); ++i) {
    if (page.state[i] != bake::TexelState::valid) continue;
    const double e = lum(exr[i]);
    err.push_back(std::abs(lum(decoded[i]) - e) / std::max(e, double(floor)));
  }
  if (err.empty()) return {{"median", 0.0}, {"p99", 0.0}, {"max", 0.0}};
  std::sort(err.begin(), err.end());
  auto at = [&](double q) { return err[std::min(err.size() - 1, std::size_t(q * double(err.size())))]; };
  return {{"median", at(0.5)}, {"p99", at(0.99)}, {"max", err.back()}, {"floor", floor}};
}

Result<void> write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) return Error{ErrorCode::io, path.string() + ": cannot write"};
  return {};
}

Result<std::vector<std::uint8_t>> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return Error{ErrorCode::io, path.string() + ": cannot read back"};
  return bytes;
}

struct Encoded {
  std::string file, mime_type;
  json entry;
  double range = 0.0;
};

Result<Encoded> write_rgbx(const bake::Page& page, const std::vector<glm::vec3>& exr, encode::Rgbx kind,
                           const std::string& name, const StagedDirectory& staged) {
  const float range = encode::range_of(exr);
  const std::vector<std::uint8_t> rgba = encode::encode_rgbx(exr, range, kind);
  if (auto r = image_io::write_png(staged.staged(name), page.width, page.height, 4, rgba.data()); !r) return r.error();
  const float floor = kind == encode::Rgbx::rgbm ? range / (255.0f * 255.0f) : range / 255.0f / 255.0f;
  Encoded out{name, "image/png", {{"file", name}, {"range", range}}, range};
  out.entry["error"] = error_against(page, exr, encode::decode_rgbx(rgba, range, kind), floor);
  return out;
}

Result<Encoded> write_ktx2(const bake::Page& page, const std::vector<glm::vec3>& exr, const LightmapFormats& f,
                           const std::string& name, const StagedDirectory& staged) {
  std::vector<encode::RgbImage> levels{{page.width, page.height, exr}};
  std::vector<std::uint8_t> holds(exr.size());
  for (std::size_t i = 0; i < holds.size(); ++i) holds[i] = page.state[i] != bake::TexelState::empty;
  while (f.mips && (levels.back().width > 1 || levels.back().height > 1)) {
    std::vector<std::uint8_t> below;
    levels.push_back(encode::next_mip_level(levels.back(), holds, below));
    holds = std::move(below);
  }
  const std::vector<std::uint8_t> bytes = encode::ktx2_bytes(levels, f.ktx2, "kiln " KILN_VERSION);
  if (auto r = write_bytes(staged.staged(name), bytes); !r) return r.error();
  auto back = encode::read_ktx2(bytes);
  if (!back) return Error{ErrorCode::internal, name + ": " + back.error().message};
  const bool half = f.ktx2 == encode::Ktx2Format::rgba16f;
  Encoded out{name, "image/ktx2", {{"file", name}, {"format", half ? "rgba16f" : "e5b9g9r9"}, {"levels", levels.size()}}};
  out.entry["error"] = error_against(page, exr, back->levels[0].texels, half ? 6.1e-5f : 1e-6f);
  return out;
}

// The shadowmask as an 8-bit RGBA PNG, linear (channel c = Page::shadowmask's c), as engines load one.
Result<void> write_shadowmask_png(const bake::Page& page, const std::string& name, const StagedDirectory& staged) {
  std::vector<std::uint8_t> rgba(page.shadowmask.size() * 4);
  for (std::size_t i = 0; i < page.shadowmask.size(); ++i)
    for (int c = 0; c < 4; ++c)
      rgba[4 * i + c] = std::uint8_t(std::lround(std::clamp(page.shadowmask[i][c], 0.0f, 1.0f) * 255.0f));
  return image_io::write_png(staged.staged(name), page.width, page.height, 4, rgba.data());
}

}  // namespace

Result<LightmapFormats> parse_formats(const std::string& format, const std::string& ktx2, bool mips, bool embed) {
  LightmapFormats out;
  std::stringstream list(format);
  for (std::string item; std::getline(list, item, ',');) {
    if (item != "exr" && item != "rgbm" && item != "rgbd" && item != "ktx2")
      return Error{ErrorCode::usage, "format takes exr, rgbm, rgbd and ktx2, comma-separated (got \"" + item + "\")"};
    if (std::find(out.order.begin(), out.order.end(), item) == out.order.end()) out.order.push_back(item);
  }
  if (out.order.empty()) return Error{ErrorCode::usage, "format names no encoding"};
  out.ktx2 = ktx2 == "e5b9g9r9" ? encode::Ktx2Format::e5b9g9r9 : encode::Ktx2Format::rgba16f;
  out.mips = mips;
  out.embed = embed;
  return out;
}

Result<PageFiles> write_page_files(const bake::Page& page, int p, const LightmapFormats& formats,
                                   const StagedDirectory& staged) {
  const std::string stem = "lightmap-" + std::to_string(p);
  if (auto r = bake::write_lightmap_exr(page, staged.staged(stem + ".exr"), formats.directional); !r)
    return r.error();
  PageFiles out;
  out.entry = {{"page", p}, {"file", stem + ".exr"}, {"width", page.width}, {"height", page.height}};
  out.entry["encodings"] = json::object();
  if (!page.shadowmask.empty()) {
    const std::string name = "shadowmask-" + std::to_string(p) + ".png";
    if (auto r = write_shadowmask_png(page, name, staged); !r) return r.error();
    out.entry["shadowmask"] = name;
    out.glb.shadowmask = name;
  }
  const std::vector<glm::vec3> exr = baked_values(page);
  for (const std::string& name : formats.order) {
    Encoded e{stem + ".exr", "image/x-exr", {{"file", stem + ".exr"}}};
    if (name == "rgbm" || name == "rgbd") {
      const auto kind = name == "rgbm" ? encode::Rgbx::rgbm : encode::Rgbx::rgbd;
      auto w = write_rgbx(page, exr, kind, stem + "-" + name + ".png", staged);
      if (!w) return w.error();
      e = std::move(*w);
    } else if (name == "ktx2") {
      auto w = write_ktx2(page, exr, formats, stem + ".ktx2", staged);
      if (!w) return w.error();
      e = std::move(*w);
    }
    out.entry["encodings"][name] = e.entry;
    out.glb.files.push_back({name, e.file});
    if (out.glb.file.empty()) {
      out.glb.file = e.file;
      out.glb.encoding = name;
      out.glb.range = e.range;
    }
    if (formats.embed && out.glb.embedded.empty() && name != "exr") {
      auto bytes = read_bytes(staged.staged(e.file));
      if (!bytes) return bytes.error();
      out.glb.embedded = std::move(*bytes);
      out.glb.embedded_mime_type = e.mime_type;
    }
  }
  return out;
}

}  // namespace kiln::output
