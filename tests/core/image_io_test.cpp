// kiln/core/image_io.h (OpenImageIO) reads back what it writes.
#include "kiln/core/image_io.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace kiln {
namespace {

TEST(ImageIo, PngRoundTripIsExact) {
  test::TempDir dir;
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::uint8_t((i * 37 + 11) % 256);
  auto written = image_io::write_png(dir.path() / "a.png", w, h, 3, rgb.data());
  ASSERT_TRUE(written) << written.error().message;
  auto back = image_io::read_file(dir.path() / "a.png");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->width, w);
  ASSERT_EQ(back->height, h);
  ASSERT_EQ(back->channels, 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) EXPECT_EQ(std::lround(back->pixels[i] * 255.0f), rgb[i]) << i;

  // The same bytes from memory, the format named by the extension of the name.
  std::ifstream in(dir.path() / "a.png", std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto mem = image_io::read_memory(bytes.data(), bytes.size(), "memory.png", true);
  ASSERT_TRUE(mem) << mem.error().message;
  EXPECT_EQ(mem->pixels, back->pixels);
}

// Environment maps in Radiance's format: RGBE texels (mantissa × 2^(exponent − 136)) as linear floats.
TEST(ImageIo, RadianceHdrReadsAsLinearFloats) {
  test::TempDir dir;
  {
    std::ofstream out(dir.path() / "two.hdr", std::ios::binary);
    out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n";
    const unsigned char texels[8] = {128, 64, 32, 129, 128, 128, 128, 137};  // (1, .5, .25) and (256, 256, 256)
    out.write(reinterpret_cast<const char*>(texels), sizeof texels);
  }
  auto hdr = image_io::read_file(dir.path() / "two.hdr");
  ASSERT_TRUE(hdr) << hdr.error().message;
  ASSERT_EQ(hdr->width, 2);
  ASSERT_EQ(hdr->height, 1);
  ASSERT_EQ(hdr->channels, 3);
  const std::vector<float> expected = {1.0f, 0.5f, 0.25f, 256.0f, 256.0f, 256.0f};
  EXPECT_EQ(hdr->pixels, expected);
}

TEST(ImageIo, SrgbToLinearIsTheSrgbCurve) {
  std::vector<float> rgba;
  for (int i = 0; i <= 20; ++i) rgba.insert(rgba.end(), {i / 20.0f, i / 40.0f, 1.0f - i / 20.0f, 0.25f});
  const auto before = rgba;
  ASSERT_TRUE(image_io::srgb_to_linear(rgba.data(), rgba.size() / 4));
  auto curve = [](double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); };
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    if (i % 4 == 3) {
      EXPECT_EQ(rgba[i], before[i]) << "alpha must stay as it is";
    } else {
      EXPECT_NEAR(rgba[i], curve(before[i]), 2e-4) << i;
    }
  }
}

TEST(ImageIo, BadFilesAreBadInputWithAReason) {
  test::TempDir dir;
  { std::ofstream(dir.path() / "text.png") << "not an image at all"; }
  auto bad = image_io::read_file(dir.path() / "text.png");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::bad_input);
  EXPECT_FALSE(bad.error().message.empty());
  EXPECT_EQ(bad.error().message.find('\n'), std::string::npos);
  EXPECT_EQ(bad.error().message.rfind((dir.path() / "text.png").string() + ": ", 0), 0u) << bad.error().message;
  auto missing = image_io::read_file(dir.path() / "missing.exr");
  EXPECT_FALSE(missing);
  const std::uint8_t px[3] = {1, 2, 3};
  auto unwritable = image_io::write_png(dir.path() / "no-dir" / "x.png", 1, 1, 3, px);
  ASSERT_FALSE(unwritable);
  EXPECT_EQ(unwritable.error().code, ErrorCode::io);
  EXPECT_NE(unwritable.error().message.find("x.png"), std::string::npos) << unwritable.error().message;
}

}  // namespace
}  // namespace kiln
