// kiln/encode/rgbm.h — a float RGB lightmap in 8-bit RGBA: RGBM (a multiplier in alpha) or RGBD (a
// divisor in alpha), both linear (not sRGB) and scaled by a range, the largest value they hold:
//
//   RGBM: E = range · rgb · a          RGBD: E = range · rgb / (255 · a)      (rgb, a in 0–1)
//
// Both keep the brightest channel of every texel within 1/255 of its value (relative) down to
// range / 255, and every channel within half a step of 8 bits (absolute: range · a / 510 for RGBM,
// range / (510 · 255 · a) for RGBD) — RGBM spends its precision near the range, RGBD near zero.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace kiln::encode {

enum class Rgbx { rgbm, rgbd };

std::string_view to_string(Rgbx kind);

// The smallest range that holds every value of `rgb` (at least a tiny positive value, so that a black
// page still decodes).
float range_of(std::span<const glm::vec3> rgb);

// Four bytes per texel, in the order of `rgb`. Values above the range are clamped to it; negative and
// non-finite values are written as 0.
std::vector<std::uint8_t> encode_rgbx(std::span<const glm::vec3> rgb, float range, Rgbx kind);
// The inverse: one value per four bytes.
std::vector<glm::vec3> decode_rgbx(std::span<const std::uint8_t> rgba, float range, Rgbx kind);

}  // namespace kiln::encode
