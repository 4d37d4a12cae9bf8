// Reading the EXR files kiln writes, for the command-line and runtime tests (through kiln/core/exr.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kiln/core/exr.h"

namespace kiln::test {

// One channel as floats, with the image's width and height; a failed read fails the test and gives an
// empty channel of size 0 × 0.
inline std::vector<float> read_exr_channel(const std::filesystem::path& exr, const char* name, int& w, int& h) {
  auto image = exr::read(exr, {name});
  w = h = 0;
  if (!image) {
    ADD_FAILURE() << image.error().message;
    return {};
  }
  w = image->width;
  h = image->height;
  return std::move(image->channels[0].values);
}

// The channel names, in the file's (alphabetical) order.
inline std::vector<std::string> exr_channels(const std::filesystem::path& exr) {
  auto info = exr::read_info(exr);
  if (!info) {
    ADD_FAILURE() << info.error().message;
    return {};
  }
  std::vector<std::string> names;
  for (const auto& c : info->channels) names.push_back(c.name);
  return names;
}

// Every channel of the file is stored as `type`, the file compressed with `compression`: the layout
// docs/formats.md gives each file kiln writes.
inline void expect_exr_layout(const std::filesystem::path& exr, exr::PixelType type, exr::Compression compression) {
  auto info = exr::read_info(exr);
  ASSERT_TRUE(info) << info.error().message;
  EXPECT_EQ(info->compression, compression) << exr;
  for (const auto& c : info->channels) EXPECT_EQ(c.type, type) << exr << " channel " << c.name;
}

}  // namespace kiln::test
