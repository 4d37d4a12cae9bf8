// kiln/core/exr.h — OpenEXR files: every EXR kiln writes (lightmap pages, probe cubes, the split-sum
// table, `kiln view --hdr-output`) or reads (the runtime, `kiln probes --env map.exr`) goes through here.
//
// An image is a set of named channels ("R", "direct.G", "state.Y"), each width × height floats, row-major,
// top row first; files are single-part scanline images whose data window starts at (0, 0).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kiln/core/result.h"

namespace kiln::exr {

// How a channel is stored in the file (OpenEXR's UINT, HALF, FLOAT). kiln writes half and float32 only.
enum class PixelType { uint32, half, float32 };

// OpenEXR's compressions, in the order of its ids. kiln writes zip (16 scanlines per block).
enum class Compression { none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab };

struct Channel {
  std::string name;
  std::vector<float> values;  // width × height
};

struct Image {
  int width = 0, height = 0;
  std::vector<Channel> channels;

  // The channel called `name`, or null.
  const Channel* find(std::string_view name) const;
};

struct ChannelInfo {
  std::string name;
  PixelType type = PixelType::half;
};

// A file's header: its size, its channels in the file's (alphabetical) order and its compression.
struct Info {
  int width = 0, height = 0;
  std::vector<ChannelInfo> channels;
  Compression compression = Compression::none;

  bool has(std::string_view name) const;
};

// Writes every channel of `image` as `type`. Half rounds to nearest; values beyond half's range
// (±65504) become infinities, so callers clamp first. Errors: ErrorCode::io, "<path>: <reason>";
// ErrorCode::internal when a channel's size is not width × height or `type` is uint32.
Result<void> write(const std::filesystem::path& path, const Image& image, PixelType type,
                   Compression compression = Compression::zip);

// Interleaved RGB floats (3 per pixel, width × height pixels) as the channels R, G, B.
Result<void> write_rgb(const std::filesystem::path& path, int width, int height, const std::vector<float>& rgb,
                       PixelType type, Compression compression = Compression::zip);

// The header alone. Errors: ErrorCode::bad_input, "<path>: <reason>" (missing, not OpenEXR, damaged,
// an implausible size).
Result<Info> read_info(const std::filesystem::path& path);

// The channels called `names` as floats, in that order, whatever their type in the file. A channel the
// file lacks reads as `fallback[i]` where `i < fallback.size()`, and is an error otherwise. Errors:
// ErrorCode::bad_input, "<path>: <reason>", as read_info's, and for a missing channel or truncated pixels.
Result<Image> read(const std::filesystem::path& path, const std::vector<std::string>& names,
                   const std::vector<float>& fallback = {});

}  // namespace kiln::exr
