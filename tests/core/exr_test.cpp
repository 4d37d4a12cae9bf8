// kiln/core/exr.h: channels round-trip with their names, types and compression; damaged files are bad
// input naming the file, never a crash.
#include "kiln/core/exr.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util.h"

namespace kiln {
namespace {

// A w × h gradient with every channel different, interleaved.
std::vector<float> gradient(int w, int h, int channels) {
  std::vector<float> v(std::size_t(w) * h * channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        v[(std::size_t(y) * w + x) * channels + c] = float(x + 7 * y + 31 * c) / 128.0f;
  return v;
}

// Back to interleaved RGB, as write_rgb takes it.
std::vector<float> interleave(const exr::Image& im) {
  const std::size_t n = std::size_t(im.width) * im.height;
  std::vector<float> v(n * im.channels.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < im.channels.size(); ++c) v[im.channels.size() * i + c] = im.channels[c].values[i];
  return v;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(Exr, RgbRoundTripInFloatAndHalf) {
  test::TempDir dir;
  const int w = 5, h = 3;
  const auto rgb = gradient(w, h, 3);
  ASSERT_TRUE(exr::write_rgb(dir.path() / "f.exr", w, h, rgb, exr::PixelType::float32, exr::Compression::none));
  ASSERT_TRUE(exr::write_rgb(dir.path() / "h.exr", w, h, rgb, exr::PixelType::half, exr::Compression::zip));
  auto f = exr::read(dir.path() / "f.exr", {"R", "G", "B"});
  auto hh = exr::read(dir.path() / "h.exr", {"R", "G", "B"});
  ASSERT_TRUE(f && hh);
  EXPECT_EQ(f->width, w);
  EXPECT_EQ(f->height, h);
  EXPECT_EQ(interleave(*f), rgb);  // float is exact
  const auto half_rgb = interleave(*hh);
  ASSERT_EQ(half_rgb.size(), rgb.size());
  for (std::size_t i = 0; i < rgb.size(); ++i) EXPECT_NEAR(half_rgb[i], rgb[i], rgb[i] / 1024.0f + 1e-6f) << i;

  auto info = exr::read_info(dir.path() / "h.exr");
  ASSERT_TRUE(info) << info.error().message;
  EXPECT_EQ(info->width, w);
  EXPECT_EQ(info->height, h);
  EXPECT_EQ(info->compression, exr::Compression::zip);
  ASSERT_EQ(info->channels.size(), 3u);
  for (const auto& c : info->channels) EXPECT_EQ(c.type, exr::PixelType::half) << c.name;
  auto finfo = exr::read_info(dir.path() / "f.exr");
  ASSERT_TRUE(finfo);
  EXPECT_EQ(finfo->compression, exr::Compression::none);
  for (const auto& c : finfo->channels) EXPECT_EQ(c.type, exr::PixelType::float32) << c.name;
}

TEST(Exr, NamedLayersRoundTripAndMissingChannelsFallBack) {
  test::TempDir dir;
  exr::Image image;
  image.width = 4;
  image.height = 2;
  for (const char* name : {"R", "G", "B", "direct.R", "ao.Y", "state.Y"}) {
    exr::Channel c{name, {}};
    for (int i = 0; i < 8; ++i) c.values.push_back(float(i) + float(image.channels.size()) / 8.0f);
    image.channels.push_back(std::move(c));
  }
  const auto path = dir.path() / "layers.exr";
  ASSERT_TRUE(exr::write(path, image, exr::PixelType::half));
  auto info = exr::read_info(path);
  ASSERT_TRUE(info);
  std::vector<std::string> names;
  for (const auto& c : info->channels) names.push_back(c.name);
  // OpenEXR keeps channels sorted by name.
  EXPECT_EQ(names, (std::vector<std::string>{"B", "G", "R", "ao.Y", "direct.R", "state.Y"}));
  EXPECT_TRUE(info->has("direct.R"));
  EXPECT_FALSE(info->has("direct.G"));

  auto back = exr::read(path, {"state.Y", "direct.R", "indirect.R"}, {0.0f, 0.0f, 7.5f});
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->channels.size(), 3u);
  EXPECT_EQ(back->channels[0].name, "state.Y");
  EXPECT_EQ(back->channels[0].values, image.find("state.Y")->values);  // these values are exact in half
  EXPECT_EQ(back->channels[1].values, image.find("direct.R")->values);
  EXPECT_EQ(back->channels[2].values, std::vector<float>(8, 7.5f));  // absent: the fallback
  ASSERT_NE(back->find("direct.R"), nullptr);
  EXPECT_EQ(back->find("direct.G"), nullptr);

  auto missing = exr::read(path, {"R", "direct.G"});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::bad_input);
  EXPECT_EQ(missing.error().message, path.string() + ": has no channel direct.G");
}

TEST(Exr, DamagedFilesAreBadInputNamingTheFile) {
  test::TempDir dir;
  const auto good = dir.path() / "good.exr";
  ASSERT_TRUE(exr::write_rgb(good, 64, 64, gradient(64, 64, 3), exr::PixelType::half));
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 400u);

  const auto garbage = dir.path() / "garbage.exr", truncated = dir.path() / "truncated.exr",
             headless = dir.path() / "headless.exr", empty = dir.path() / "empty.exr";
  std::ofstream(garbage, std::ios::binary) << "not an OpenEXR file at all";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);  // header whole, pixels cut
  std::ofstream(headless, std::ios::binary) << bytes.substr(0, 40);                 // header cut
  std::ofstream(empty, std::ios::binary) << "";
  for (const auto& path : {garbage, truncated, headless, empty, dir.path() / "missing.exr", dir.path()}) {
    auto r = exr::read(path, {"R", "G", "B"});
    ASSERT_FALSE(r) << path;
    EXPECT_EQ(r.error().code, ErrorCode::bad_input) << path;
    EXPECT_TRUE(starts_with(r.error().message, path.string() + ": ")) << r.error().message;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << r.error().message;
  }
  for (const auto& path : {garbage, headless, empty}) {
    auto r = exr::read_info(path);
    ASSERT_FALSE(r) << path;
    EXPECT_TRUE(starts_with(r.error().message, path.string() + ": ")) << r.error().message;
  }
}

TEST(Exr, WriteErrorsNameTheFile) {
  test::TempDir dir;
  const auto unwritable = dir.path() / "no-dir" / "x.exr";
  auto r = exr::write_rgb(unwritable, 1, 1, {1.0f, 2.0f, 3.0f}, exr::PixelType::float32);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::io);
  EXPECT_TRUE(starts_with(r.error().message, unwritable.string() + ": ")) << r.error().message;

  exr::Image wrong;
  wrong.width = 2;
  wrong.height = 2;
  wrong.channels.push_back({"R", std::vector<float>(3)});
  auto mismatch = exr::write(dir.path() / "wrong.exr", wrong, exr::PixelType::half);
  ASSERT_FALSE(mismatch);
  EXPECT_EQ(mismatch.error().code, ErrorCode::internal);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "wrong.exr"));
}

}  // namespace
}  // namespace kiln
