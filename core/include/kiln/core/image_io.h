// kiln/core/image_io.h — image files other than OpenEXR, through OpenImageIO (linked by kiln::core's
// image_io.cpp alone): textures decoded from memory (PNG, JPEG, BMP, GIF, HDR, WebP), Radiance .hdr
// environment maps, sRGB to linear, and the 8-bit PNGs written for people to look at. OpenEXR files go
// through kiln/core/exr.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "kiln/core/result.h"

namespace kiln::image_io {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width × height × channels, row-major, top row first
};

// A whole image file as float pixels (8-bit formats scaled to 0–1). Errors: ErrorCode::bad_input,
// "<path>: <reason>".
Result<Image> read_file(const std::filesystem::path& path);

// An encoded image in memory; `name` names its format by its extension ("memory.png");
// `unassociated_alpha` keeps colour unpremultiplied. Errors: ErrorCode::bad_input with the reason alone
// (the caller knows where the bytes came from).
Result<Image> read_memory(const void* data, std::size_t size, const char* name, bool unassociated_alpha);

// `channels` × width × height 8-bit pixels as a PNG file, whatever the path's extension; a fourth channel
// is written as it is (unassociated alpha). Errors:
// ErrorCode::io, "<path>: <reason>".
Result<void> write_png(const std::filesystem::path& path, int width, int height, int channels,
                       const std::uint8_t* pixels);

// sRGB-encoded RGBA floats (4 per pixel) to linear in place, alpha left as it is: OpenImageIO's colour
// processor. Errors: ErrorCode::internal.
Result<void> srgb_to_linear(float* rgba, std::size_t pixels);

}  // namespace kiln::image_io
