// kiln/encode/ktx2.h — lightmap pages as KTX2 textures (the Khronos container, version 2): linear RGB in
// VK_FORMAT_R16G16B16A16_SFLOAT (alpha 1) or VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 (shared exponent, 4 bytes),
// one 2-D image with optional mip levels, no supercompression, the first row at the top (KTXorientation
// "rd", as glTF reads textures), and a reader for the same files.
//
// Precision: RGBA16F keeps every channel within 2^-11 of its value (relative, half's 11-bit significand)
// up to 65504; E5B9G9R9 keeps the brightest channel within 2^-9 (relative) and every channel within half
// a step of the brightest channel's 9-bit mantissa, up to 65408.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/result.h"

namespace kiln::encode {

enum class Ktx2Format : std::uint32_t {
  rgba16f = 97,     // VK_FORMAT_R16G16B16A16_SFLOAT
  e5b9g9r9 = 123,   // VK_FORMAT_E5B9G9R9_UFLOAT_PACK32
};

// A float RGB image, row-major, the first row at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<glm::vec3> texels;
};

// The level below `image`: each texel the mean of the (up to) 2 × 2 texels above it that hold a value
// (`holds`, per texel of `image`; empty: all do); `holds_below` receives the same for the new level.
RgbImage next_mip_level(const RgbImage& image, std::span<const std::uint8_t> holds, std::vector<std::uint8_t>& holds_below);

// The file's bytes: `levels` are the base image and the levels below it, each half the size of the one
// above (rounded down, at least 1), as next_mip_level makes them.
std::vector<std::uint8_t> ktx2_bytes(std::span<const RgbImage> levels, Ktx2Format format, const std::string& writer);

struct Ktx2File {
  Ktx2Format format = Ktx2Format::rgba16f;
  std::vector<RgbImage> levels;  // the base image first
};

// Reads what ktx2_bytes writes (uncompressed 2-D RGBA16F or E5B9G9R9, any level count). Errors:
// ErrorCode::bad_input naming the problem ("not a KTX2 file", "level 2 lies outside the file", ...).
Result<Ktx2File> read_ktx2(std::span<const std::uint8_t> bytes);

// One texel to E5B9G9R9 and back (the rules of the Vulkan and OpenGL specifications).
std::uint32_t pack_e5b9g9r9(const glm::vec3& rgb);
glm::vec3 unpack_e5b9g9r9(std::uint32_t packed);

}  // namespace kiln::encode
