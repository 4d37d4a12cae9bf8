// OpenEXR files (exr.h) with OpenEXR's C++ API. OpenEXR reports every failure, damaged files included,
// by throwing; each entry point turns that into an Error naming the file.
#include "kiln/core/exr.h"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <thread>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

namespace kiln::exr {

namespace fs = std::filesystem;

namespace {

static_assert(int(Compression::dwab) == int(Imf::DWAB_COMPRESSION), "Compression mirrors OpenEXR's ids");

// Larger images are refused before any allocation: a damaged header must not ask for gigabytes.
constexpr int kMaxSide = 65536;
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 28;

Imf::PixelType imf_type(PixelType t) {
  switch (t) {
    case PixelType::uint32: return Imf::UINT;
    case PixelType::half: return Imf::HALF;
    case PixelType::float32: break;
  }
  return Imf::FLOAT;
}

PixelType our_type(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT: return PixelType::uint32;
    case Imf::HALF: return PixelType::half;
    default: return PixelType::float32;
  }
}

// OpenEXR's messages can span lines; kiln's errors are one line.
std::string first_line(const char* what) {
  std::string s = what ? what : "";
  s = s.substr(0, s.find('\n'));
  return s.empty() ? "unknown OpenEXR error" : s;
}

// One channel to write: `count` floats from `first`, `stride` floats apart.
struct Source {
  const std::string* name;
  const float* first;
  std::size_t stride;
};

Result<void> write_sources(const fs::path& path, int width, int height, const std::vector<Source>& sources,
                           PixelType type, Compression compression) {
  const std::string file = path.string();
  if (type == PixelType::uint32) return Error{ErrorCode::internal, file + ": kiln writes half or float EXR channels"};
  if (width <= 0 || height <= 0 || sources.empty())
    return Error{ErrorCode::internal, file + ": an EXR image needs pixels and at least one channel"};
  const std::size_t n = std::size_t(width) * std::size_t(height);
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::Compression(int(compression));
    Imf::FrameBuffer fb;
    // Half channels are converted here, with Imath's round-to-nearest, rather than left to the library.
    std::vector<std::vector<half>> halves;
    halves.reserve(sources.size());
    for (const Source& s : sources) {
      header.channels().insert(*s.name, Imf::Channel(imf_type(type)));
      if (type == PixelType::half) {
        std::vector<half>& h = halves.emplace_back(n);
        for (std::size_t i = 0; i < n; ++i) h[i] = half(s.first[i * s.stride]);
        fb.insert(*s.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()), sizeof(half),
                                      sizeof(half) * std::size_t(width)));
      } else {
        // OpenEXR's Slice takes a mutable pointer for both directions; an output file only reads it.
        char* base = reinterpret_cast<char*>(const_cast<float*>(s.first));
        fb.insert(*s.name, Imf::Slice(Imf::FLOAT, base, sizeof(float) * s.stride,
                                      sizeof(float) * s.stride * std::size_t(width)));
      }
    }
    // A lightmap page's ZIP blocks take seconds to compress on one core; OpenEXR compresses them in
    // parallel, and writes them in order, once its thread pool has threads.
    static const bool pool = [] {
      if (Imf::globalThreadCount() == 0) Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
      return true;
    }();
    (void)pool;
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(height);
  } catch (const std::exception& e) {
    return Error{ErrorCode::io, file + ": cannot write it as OpenEXR: " + first_line(e.what())};
  }
  return {};
}

// The checks every read starts with: the file is there, and its header describes a plausible image.
Result<Info> info_of(const fs::path& path, const Imf::Header& header) {
  const std::string file = path.string();
  const Imath::Box2i dw = header.dataWindow();
  Info info;
  const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1, h = std::int64_t(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || std::uint64_t(w * h) > kMaxPixels)
    return bad_input(file, "has an invalid data window");
  info.width = int(w);
  info.height = int(h);
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
    info.channels.push_back({it.name(), our_type(it.channel().type)});
  info.compression = Compression(int(header.compression()));
  return info;
}

Result<void> must_exist(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return bad_input(path.string(), "no such file");
  if (!fs::is_regular_file(path, ec)) return bad_input(path.string(), "not a file");
  return {};
}

}  // namespace

const Channel* Image::find(std::string_view name) const {
  for (const Channel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

bool Info::has(std::string_view name) const {
  for (const ChannelInfo& c : channels)
    if (c.name == name) return true;
  return false;
}

Result<void> write(const fs::path& path, const Image& image, PixelType type, Compression compression) {
  const std::size_t n = std::size_t(std::max(image.width, 0)) * std::size_t(std::max(image.height, 0));
  std::vector<Source> sources;
  for (const Channel& c : image.channels) {
    if (c.values.size() != n)
      return Error{ErrorCode::internal, path.string() + ": channel " + c.name + " holds " +
                                            std::to_string(c.values.size()) + " values, not " + std::to_string(n)};
    sources.push_back({&c.name, c.values.data(), 1});
  }
  return write_sources(path, image.width, image.height, sources, type, compression);
}

Result<void> write_rgb(const fs::path& path, int width, int height, const std::vector<float>& rgb, PixelType type,
                       Compression compression) {
  static const std::string names[3] = {"R", "G", "B"};
  if (width <= 0 || height <= 0 || rgb.size() != std::size_t(width) * std::size_t(height) * 3)
    return Error{ErrorCode::internal,
                 path.string() + ": RGB pixels do not match " + std::to_string(width) + "x" + std::to_string(height)};
  std::vector<Source> sources;
  for (int c = 0; c < 3; ++c) sources.push_back({&names[c], rgb.data() + c, 3});
  return write_sources(path, width, height, sources, type, compression);
}

Result<Info> read_info(const fs::path& path) {
  if (auto r = must_exist(path); !r) return r.error();
  try {
    Imf::InputFile in(path.string().c_str());
    return info_of(path, in.header());
  } catch (const std::exception& e) {
    return bad_input(path.string(), "cannot read it as OpenEXR: " + first_line(e.what()));
  }
}

Result<Image> read(const fs::path& path, const std::vector<std::string>& names, const std::vector<float>& fallback) {
  const std::string file = path.string();
  if (auto r = must_exist(path); !r) return r.error();
  try {
    Imf::InputFile in(file.c_str());
    auto info = info_of(path, in.header());
    if (!info) return info.error();
    const Imath::Box2i dw = in.header().dataWindow();
    Image img;
    img.width = info->width;
    img.height = info->height;
    const std::size_t n = std::size_t(img.width) * std::size_t(img.height);
    Imf::FrameBuffer fb;
    img.channels.resize(names.size());
    for (std::size_t c = 0; c < names.size(); ++c) {
      const bool present = info->has(names[c]);
      if (!present && c >= fallback.size()) return bad_input(file, "has no channel " + names[c]);
      img.channels[c].name = names[c];
      img.channels[c].values.assign(n, present ? 0.0f : fallback[c]);
      if (!present) continue;
      // The slice's origin is pixel (0, 0), wherever the data window starts.
      char* base = reinterpret_cast<char*>(img.channels[c].values.data()) -
                   (std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * img.width) * std::ptrdiff_t(sizeof(float));
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * std::size_t(img.width)));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return img;
  } catch (const std::exception& e) {
    return bad_input(file, "cannot read it as OpenEXR: " + first_line(e.what()));
  }
}

}  // namespace kiln::exr
