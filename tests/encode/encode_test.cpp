// kiln::encode: RGBM and RGBD within their stated error, E5B9G9R9 by the specification's rules, and KTX2
// files read back as written, with the container's fields where the specification puts them.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "kiln/encode/ktx2.h"
#include "kiln/encode/rgbm.h"

namespace kiln::encode {
namespace {

// Values over six decades, in random hues.
std::vector<glm::vec3> spread_values(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<glm::vec3> out;
  for (std::size_t i = 0; i < n; ++i) {
    const float top = 1e3f * std::pow(10.0f, -6.0f * u(rng));
    out.push_back(top * glm::vec3(1.0f, u(rng), u(rng) * u(rng)));
  }
  out.push_back(glm::vec3(0.0f));
  return out;
}

class Rgbx : public ::testing::TestWithParam<encode::Rgbx> {};

TEST_P(Rgbx, KeepsTheBrightestChannelWithinOne255thAndEveryChannelWithinHalfAStep) {
  const std::vector<glm::vec3> in = spread_values(20000);
  const float range = range_of(in);
  float top = 0.0f;
  for (const glm::vec3& c : in) top = std::max({top, c.r, c.g, c.b});
  EXPECT_EQ(range, top);
  const std::vector<std::uint8_t> bytes = encode_rgbx(in, range, GetParam());
  const std::vector<glm::vec3> out = decode_rgbx(bytes, range, GetParam());
  ASSERT_EQ(out.size(), in.size());
  std::size_t checked = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const float a = bytes[4 * i + 3];
    const float half_step = GetParam() == encode::Rgbx::rgbm ? range * a / 255.0f / 510.0f : range / (510.0f * a);
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(out[i][k] - in[i][k]), half_step * 1.001f) << i << " " << k;
    if (in[i].r >= range / 255.0f) {
      EXPECT_LE(std::abs(out[i].r - in[i].r), in[i].r / 255.0f) << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000u);
}

TEST_P(Rgbx, ClampsAboveTheRangeAndWritesBadValuesAsZero) {
  const std::vector<glm::vec3> in = {{10.0f, 1.0f, 0.0f}, {NAN, -1.0f, INFINITY}};
  const std::vector<glm::vec3> out = decode_rgbx(encode_rgbx(in, 2.0f, GetParam()), 2.0f, GetParam());
  EXPECT_NEAR(out[0].r, 2.0f, 1e-6f);
  EXPECT_NEAR(out[0].g, 1.0f, 2.0f / 255.0f);
  EXPECT_EQ(out[1], glm::vec3(0.0f));
}

INSTANTIATE_TEST_SUITE_P(Kinds, Rgbx, ::testing::Values(encode::Rgbx::rgbm, encode::Rgbx::rgbd),
                         [](const auto& p) { return std::string(to_string(p.param)); });

TEST(E5b9g9r9, PacksBySharedExponentWithinHalfAMantissaStep) {
  // Exact cases: 1 = 256 × 2^(16 − 15 − 9); 0; the largest value 511/512 × 2^16.
  EXPECT_EQ(unpack_e5b9g9r9(pack_e5b9g9r9({1.0f, 0.5f, 0.25f})), glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(pack_e5b9g9r9({1.0f, 0.0f, 0.0f}), (16u << 27) | 256u);
  EXPECT_EQ(unpack_e5b9g9r9(pack_e5b9g9r9(glm::vec3(0.0f))), glm::vec3(0.0f));
  EXPECT_EQ(unpack_e5b9g9r9(pack_e5b9g9r9(glm::vec3(1e9f))).r, 65408.0f);
  for (const glm::vec3& c : spread_values(20000)) {
    const glm::vec3 d = unpack_e5b9g9r9(pack_e5b9g9r9(c));
    const float top = std::max({c.r, c.g, c.b});
    EXPECT_LE(std::abs(d.r - c.r), top / 512.0f * 1.001f + 1e-30f);
    EXPECT_LE(std::abs(d.b - c.b), top / 512.0f * 1.001f + 1e-30f);
  }
}

RgbImage gradient(int w, int h) {
  RgbImage im{w, h, {}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) im.texels.push_back(glm::vec3(0.5f + x, 0.25f * y, 1000.0f / (1 + x + y)));
  return im;
}

std::uint32_t u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

TEST(Ktx2, WritesTheContainerAndReadsBackEveryLevel) {
  std::vector<RgbImage> levels{gradient(13, 6)};
  std::vector<std::uint8_t> holds(levels[0].texels.size(), 1), below;
  while (levels.back().width > 1 || levels.back().height > 1) {
    levels.push_back(next_mip_level(levels.back(), holds, below));
    holds = below;
  }
  ASSERT_EQ(levels.size(), 4u);  // 13×6, 6×3, 3×1, 1×1
  for (Ktx2Format f : {Ktx2Format::rgba16f, Ktx2Format::e5b9g9r9}) {
    const std::vector<std::uint8_t> bytes = ktx2_bytes(levels, f, "kiln test");
    EXPECT_EQ(std::string(bytes.begin() + 1, bytes.begin() + 7), "KTX 20");
    EXPECT_EQ(u32(bytes, 12), std::uint32_t(f));
    EXPECT_EQ(u32(bytes, 16), f == Ktx2Format::rgba16f ? 2u : 4u);  // typeSize
    EXPECT_EQ(u32(bytes, 20), 13u);
    EXPECT_EQ(u32(bytes, 24), 6u);
    EXPECT_EQ(u32(bytes, 40), 4u);  // levelCount
    // The descriptor: its total size, then a basic block of 24 + 16 bytes per sample.
    const std::uint32_t dfd = u32(bytes, 48), samples = f == Ktx2Format::rgba16f ? 4 : 6;
    EXPECT_EQ(u32(bytes, 52), 4 + 24 + 16 * samples);
    EXPECT_EQ(u32(bytes, dfd), u32(bytes, 52));
    EXPECT_EQ(u32(bytes, dfd + 8) >> 16, 24 + 16 * samples);
    const std::string kvd(bytes.begin() + u32(bytes, 56), bytes.begin() + u32(bytes, 56) + u32(bytes, 60));
    EXPECT_NE(kvd.find(std::string("KTXorientation\0rd\0", 18)), std::string::npos);
    // Levels from the smallest to the base, each aligned to its texel size.
    std::uint64_t previous = 0;
    for (int l = 3; l >= 0; --l) {
      std::uint64_t at;
      std::memcpy(&at, bytes.data() + 80 + 24 * l, 8);
      EXPECT_GT(at, previous);
      EXPECT_EQ(at % (f == Ktx2Format::rgba16f ? 8 : 4), 0u);
      previous = at;
    }
    auto back = read_ktx2(bytes);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->format, f);
    ASSERT_EQ(back->levels.size(), 4u);
    for (std::size_t l = 0; l < 4; ++l) {
      ASSERT_EQ(back->levels[l].width, levels[l].width);
      for (std::size_t i = 0; i < levels[l].texels.size(); ++i) {
        const glm::vec3 a = levels[l].texels[i], b = back->levels[l].texels[i];
        const float top = std::max({a.r, a.g, a.b});
        const float tol = f == Ktx2Format::rgba16f ? 1.0f / 2048.0f : 1.0f / 512.0f;
        for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(a[k] - b[k]), tol * (f == Ktx2Format::rgba16f ? a[k] : top));
      }
    }
  }
}

TEST(Ktx2, RefusesWhatItCannotRead) {
  const std::vector<RgbImage> levels{gradient(4, 4)};
  std::vector<std::uint8_t> bytes = ktx2_bytes(levels, Ktx2Format::rgba16f, "kiln test");
  EXPECT_FALSE(read_ktx2(std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 1)));
  EXPECT_NE(read_ktx2(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 40)).error().message.find("KTX2"),
            std::string::npos);
  std::vector<std::uint8_t> other = bytes;
  other[12] = 37;  // VK_FORMAT_R8G8B8A8_UNORM
  EXPECT_FALSE(read_ktx2(other));
  bytes[0] = 0;
  EXPECT_EQ(read_ktx2(bytes).error().message, "not a KTX2 file");
}

TEST(Ktx2, MipLevelsAverageOnlyTexelsThatHoldAValue) {
  // A chart's texel beside empty ones keeps its value in the level below instead of darkening.
  RgbImage im{2, 2, {glm::vec3(4.0f), glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(2.0f)}};
  std::vector<std::uint8_t> below;
  const RgbImage one = next_mip_level(im, std::vector<std::uint8_t>{1, 0, 0, 1}, below);
  ASSERT_EQ(one.texels.size(), 1u);
  EXPECT_EQ(one.texels[0], glm::vec3(3.0f));
  EXPECT_EQ(below[0], 1);
  EXPECT_EQ(next_mip_level(im, {}, below).texels[0], glm::vec3(1.5f));
}

}  // namespace
}  // namespace kiln::encode
