// The image module: image files through OpenImageIO (image_io.h, image_codec.h), built as a shared
// object that image_io.cpp loads on first use. OpenImageIO reports most failures through geterror() and
// some by throwing; both become one-line Errors.
#include "image_codec.h"

#include <exception>
#include <string>

#include <OpenImageIO/color.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace kiln::image_io {

namespace {

// Larger images are refused before any allocation: a damaged header must not ask for gigabytes.
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 28;

std::string first_line(const std::string& why, const char* otherwise) {
  std::string line = why.substr(0, why.find('\n'));
  return line.empty() ? otherwise : line;
}

// The opened image's first subimage as floats; errors carry the reason alone.
Result<Image> read_opened(OIIO::ImageInput& in, const OIIO::ImageSpec& spec) {
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      std::uint64_t(spec.width) * std::uint64_t(spec.height) > kMaxPixels) {
    return Error{ErrorCode::bad_input,
                 "implausible image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height)};
  }
  Image out;
  out.width = spec.width;
  out.height = spec.height;
  out.channels = spec.nchannels;
  out.pixels.resize(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
  if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data()))
    return Error{ErrorCode::bad_input, "cannot decode: " + first_line(in.geterror(), "unknown error")};
  in.close();
  return out;
}

Result<Image> oiio_read_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  try {
    auto in = OIIO::ImageInput::open(file);
    if (!in) return bad_input(file, "cannot read the image: " + first_line(OIIO::geterror(), "unknown error"));
    auto image = read_opened(*in, in->spec());
    if (!image) return bad_input(file, image.error().message);
    return image;
  } catch (const std::exception& e) {
    return bad_input(file, "cannot read the image: " + first_line(e.what(), "unknown error"));
  }
}

Result<Image> oiio_read_memory(const void* data, std::size_t size, const char* name, bool unassociated_alpha) {
  try {
    OIIO::Filesystem::IOMemReader reader(data, size);
    OIIO::ImageSpec config;
    if (unassociated_alpha) config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::create(name, false, &config, &reader);
    if (!in) return Error{ErrorCode::bad_input, "cannot decode: " + first_line(OIIO::geterror(), "unknown error")};
    OIIO::ImageSpec spec;
    if (!in->set_ioproxy(&reader) || !in->open(name, spec, config))
      return Error{ErrorCode::bad_input, "cannot decode: " + first_line(in->geterror(), "unknown error")};
    return read_opened(*in, spec);
  } catch (const std::exception& e) {
    return Error{ErrorCode::bad_input, "cannot decode: " + first_line(e.what(), "unknown error")};
  }
}

Result<void> oiio_write_png(const std::filesystem::path& path, int width, int height, int channels,
                       const std::uint8_t* pixels) {
  const std::string file = path.string();
  try {
    auto out = OIIO::ImageOutput::create("png");
    if (!out) return Error{ErrorCode::internal, file + ": OpenImageIO has no PNG writer: " + OIIO::geterror()};
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
    // Alpha is data (RGBM's multiplier, RGBD's divisor): written as it is, never un-premultiplied.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (!out->open(file, spec) || !out->write_image(OIIO::TypeDesc::UINT8, pixels) || !out->close())
      return Error{ErrorCode::io, file + ": cannot write the image: " + first_line(out->geterror(), "unknown error")};
    return {};
  } catch (const std::exception& e) {
    return Error{ErrorCode::io, file + ": cannot write the image: " + first_line(e.what(), "unknown error")};
  }
}

Result<void> oiio_srgb_to_linear(float* rgba, std::size_t pixels) {
  try {
    static OIIO::ColorConfig config;
    auto processor = config.createColorProcessor("sRGB", "linear");
    if (!processor) return Error{ErrorCode::internal, "OpenImageIO has no sRGB to linear conversion"};
    if (pixels == 0) return {};
    if (pixels > kMaxPixels) return Error{ErrorCode::internal, "too many pixels to convert from sRGB"};
    processor->apply(rgba, int(pixels), 1, 4, sizeof(float), 4 * sizeof(float),
                     OIIO::stride_t(pixels) * 4 * sizeof(float));
    return {};
  } catch (const std::exception& e) {
    return Error{ErrorCode::internal, std::string("sRGB to linear: ") + e.what()};
  }
}

const detail::Codec kCodec{oiio_read_file, oiio_read_memory, oiio_write_png, oiio_srgb_to_linear};

}  // namespace

}  // namespace kiln::image_io

extern "C" __attribute__((visibility("default"))) const kiln::image_io::detail::Codec* kiln_image_io_codec(int abi) {
  return abi == kiln::image_io::detail::kCodecAbi ? &kiln::image_io::kCodec : nullptr;
}
