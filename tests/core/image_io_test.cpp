// kiln/core/image_io.h: the OpenImageIO plugin, loaded on first use, reads back what it writes.
#include "kiln/core/image_io.h"

#include <dlfcn.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace kiln {
namespace {

// A 5 × 3 gradient with every channel different.
std::vector<float> gradient(int w, int h, int channels) {
  std::vector<float> v(std::size_t(w) * h * channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c) v[(std::size_t(y) * w + x) * channels + c] = float(x + 7 * y + 31 * c) / 128.0f;
  return v;
}

TEST(ImageIo, OpenImageIoIsLoadedOnFirstUseOnly) {
  // Nothing in this test program has touched an image yet (ctest runs each test in its own process).
  EXPECT_EQ(::dlopen("libOpenImageIO.so.2.4", RTLD_NOW | RTLD_NOLOAD), nullptr) << "OpenImageIO was loaded at start-up";
  std::string why;
  ASSERT_TRUE(image_io::available(&why)) << why;
  EXPECT_NE(::dlopen("libOpenImageIO.so.2.4", RTLD_NOW | RTLD_NOLOAD), nullptr);
}

TEST(ImageIo, PngRoundTripIsExact) {
  test::TempDir dir;
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgb(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::uint8_t((i * 37 + 11) % 256);
  auto written = image_io::write_file(dir.path() / "a.png", w, h, 3, rgb.data());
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

TEST(ImageIo, ExrRoundTripInFloatAndHalf) {
  test::TempDir dir;
  const int w = 5, h = 3;
  const auto rgb = gradient(w, h, 3);
  ASSERT_TRUE(image_io::write_file(dir.path() / "f.exr", w, h, 3, rgb.data(), image_io::Type::float32));
  ASSERT_TRUE(image_io::write_file(dir.path() / "h.exr", w, h, 3, rgb.data(), image_io::Type::half, "zip"));
  auto f = image_io::read_file(dir.path() / "f.exr");
  auto hh = image_io::read_file(dir.path() / "h.exr");
  ASSERT_TRUE(f && hh);
  EXPECT_EQ(f->pixels, rgb);  // float is exact
  ASSERT_EQ(hh->pixels.size(), rgb.size());
  for (std::size_t i = 0; i < rgb.size(); ++i) EXPECT_NEAR(hh->pixels[i], rgb[i], rgb[i] / 1024.0f + 1e-6f) << i;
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
  {
    std::ofstream(dir.path() / "text.png") << "not an image at all";
  }
  auto bad = image_io::read_file(dir.path() / "text.png");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::bad_input);
  EXPECT_FALSE(bad.error().message.empty());
  EXPECT_EQ(bad.error().message.find('\n'), std::string::npos);
  auto missing = image_io::read_file(dir.path() / "missing.exr");
  EXPECT_FALSE(missing);
  const float px[3] = {1, 2, 3};
  auto unwritable = image_io::write_file(dir.path() / "no-dir" / "x.exr", 1, 1, 3, px, image_io::Type::float32);
  ASSERT_FALSE(unwritable);
  EXPECT_EQ(unwritable.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace kiln
