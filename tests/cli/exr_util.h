// Reading the EXR files kiln writes, for the command-line tests.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>

namespace kiln::test {

// One channel as floats, with the image's width and height.
inline std::vector<float> read_exr_channel(const std::filesystem::path& exr, const char* name, int& w, int& h) {
  Imf::InputFile file(exr.string().c_str());
  const auto dw = file.header().dataWindow();
  w = dw.max.x - dw.min.x + 1;
  h = dw.max.y - dw.min.y + 1;
  std::vector<float> v(std::size_t(w) * h);
  Imf::FrameBuffer fb;
  fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float), sizeof(float) * w));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return v;
}

inline std::vector<std::string> exr_channels(const std::filesystem::path& exr) {
  Imf::InputFile file(exr.string().c_str());
  std::vector<std::string> names;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
    names.push_back(it.name());
  return names;
}

}  // namespace kiln::test
