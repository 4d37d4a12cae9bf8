// RGBM and RGBD (rgbm.h).
#include "kiln/encode/rgbm.h"

#include <algorithm>
#include <cmath>

namespace kiln::encode {

namespace {

std::uint8_t byte(float v) { return std::uint8_t(std::clamp(std::lround(v), 0L, 255L)); }

glm::vec3 clean(const glm::vec3& c, float range) {
  glm::vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = std::isfinite(c[k]) ? std::clamp(c[k], 0.0f, range) : 0.0f;
  return out;
}

}  // namespace

std::string_view to_string(Rgbx kind) { return kind == Rgbx::rgbm ? "rgbm" : "rgbd"; }

float range_of(std::span<const glm::vec3> rgb) {
  float top = 0.0f;
  for (const glm::vec3& c : rgb)
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(c[k])) top = std::max(top, c[k]);
  return std::max(top, 1e-6f);
}

std::vector<std::uint8_t> encode_rgbx(std::span<const glm::vec3> rgb, float range, Rgbx kind) {
  std::vector<std::uint8_t> out(rgb.size() * 4);
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const glm::vec3 c = clean(rgb[i], range) / range;  // 0–1
    const float top = std::max({c.r, c.g, c.b});
    float alpha;  // in 1–255: RGBM's multiplier × 255, RGBD's divisor × 255
    if (kind == Rgbx::rgbm) {
      alpha = std::clamp(std::ceil(top * 255.0f), 1.0f, 255.0f);
      for (int k = 0; k < 3; ++k) out[4 * i + k] = byte(c[k] / (alpha / 255.0f) * 255.0f);
    } else {
      // E / range = rgb / (255 a): the largest divisor that keeps the brightest channel within a byte.
      alpha = top > 0.0f ? std::clamp(std::floor(1.0f / top), 1.0f, 255.0f) : 255.0f;
      for (int k = 0; k < 3; ++k) out[4 * i + k] = byte(c[k] * alpha * 255.0f);
    }
    out[4 * i + 3] = std::uint8_t(alpha);
  }
  return out;
}

std::vector<glm::vec3> decode_rgbx(std::span<const std::uint8_t> rgba, float range, Rgbx kind) {
  std::vector<glm::vec3> out(rgba.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::vec3 c(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]);
    const float a = float(rgba[4 * i + 3]);
    if (kind == Rgbx::rgbm)
      out[i] = range * (c / 255.0f) * (a / 255.0f);
    else
      out[i] = a > 0.0f ? range * (c / 255.0f) / a : glm::vec3(0.0f);
  }
  return out;
}

}  // namespace kiln::encode
