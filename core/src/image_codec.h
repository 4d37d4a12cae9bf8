// Private to kiln::core: the entry points of the image module (image_io_oiio.cpp), which image_io.cpp
// loads with dlopen on the first image it reads or writes. OpenImageIO links some 260 shared libraries;
// resolving their symbols took 0.3–0.45 s at the start of every kiln command, also of those that read no
// image, so they are loaded only when an image is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "kiln/core/image_io.h"
#include "kiln/core/result.h"

namespace kiln::image_io::detail {

// Raised whenever Codec or Image changes: a module of another build is refused, not called.
inline constexpr int kCodecAbi = 1;

// The functions of image_io.h, as the module implements them.
struct Codec {
  Result<Image> (*read_file)(const std::filesystem::path& path);
  Result<Image> (*read_memory)(const void* data, std::size_t size, const char* name, bool unassociated_alpha);
  Result<void> (*write_png)(const std::filesystem::path& path, int width, int height, int channels,
                            const std::uint8_t* pixels);
  Result<void> (*srgb_to_linear)(float* rgba, std::size_t pixels);
};

// The module's one exported symbol: its Codec, or null when `abi` is not kCodecAbi.
extern "C" using CodecEntry = const Codec* (*)(int abi);
inline constexpr const char* kCodecEntry = "kiln_image_io_codec";
inline constexpr const char* kModuleName = "libkiln_image_io.so";

}  // namespace kiln::image_io::detail
