// libkiln_imageio.so: kiln's image files through OpenImageIO, behind the C table of kiln/core/image_io.h.
// Loaded with dlopen() on the first image call, so that processes which never touch an image do not pay
// for OpenImageIO's ~260 libraries at start-up.
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include <OpenImageIO/color.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "kiln/core/image_io.h"

namespace {

constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 28;

int fail(char* error, std::size_t n, const std::string& why) {
  std::string line = why.substr(0, why.find('\n'));
  if (line.empty()) line = "unknown image error";
  if (n > 0) {
    std::strncpy(error, line.c_str(), n - 1);
    error[n - 1] = '\0';
  }
  return 1;
}

// Reads the opened image's first subimage as floats into `out`.
int read_opened(OIIO::ImageInput& in, const OIIO::ImageSpec& spec, KilnImageIoImage* out, char* error, std::size_t n) {
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      std::uint64_t(spec.width) * std::uint64_t(spec.height) > kMaxPixels) {
    return fail(error, n, "implausible image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height));
  }
  const std::size_t count = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
  auto* pixels = static_cast<float*>(std::malloc(count * sizeof(float)));
  if (!pixels) return fail(error, n, "out of memory for " + std::to_string(spec.width) + "x" + std::to_string(spec.height));
  if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels)) {
    std::free(pixels);
    return fail(error, n, "cannot decode: " + in.geterror());
  }
  in.close();
  *out = {spec.width, spec.height, spec.nchannels, pixels};
  return 0;
}

int read_file(const char* path, KilnImageIoImage* out, char* error, std::size_t n) {
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return fail(error, n, "cannot read the image: " + OIIO::geterror());
    return read_opened(*in, in->spec(), out, error, n);
  } catch (const std::exception& e) {
    return fail(error, n, std::string("cannot read the image: ") + e.what());
  }
}

int read_memory(const void* data, std::size_t size, const char* name, int unassociated_alpha, KilnImageIoImage* out,
                char* error, std::size_t n) {
  try {
    OIIO::Filesystem::IOMemReader reader(data, size);
    OIIO::ImageSpec config;
    if (unassociated_alpha) config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::create(name, false, &config, &reader);
    if (!in) return fail(error, n, "cannot decode: " + OIIO::geterror());
    OIIO::ImageSpec spec;
    if (!in->set_ioproxy(&reader) || !in->open(name, spec, config)) return fail(error, n, "cannot decode: " + in->geterror());
    return read_opened(*in, spec, out, error, n);
  } catch (const std::exception& e) {
    return fail(error, n, std::string("cannot decode: ") + e.what());
  }
}

void free_image(KilnImageIoImage* image) {
  std::free(image->pixels);
  image->pixels = nullptr;
}

OIIO::TypeDesc type_of(int t) {
  switch (t) {
    case kiln_imageio_uint8: return OIIO::TypeDesc::UINT8;
    case kiln_imageio_half: return OIIO::TypeDesc::HALF;
    default: return OIIO::TypeDesc::FLOAT;
  }
}

int write_file(const char* path, int width, int height, int channels, int pixel_type, const void* pixels, int file_type,
               const char* compression, char* error, std::size_t n) {
  try {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return fail(error, n, "no writer for this file type: " + OIIO::geterror());
    OIIO::ImageSpec spec(width, height, channels, type_of(file_type));
    if (compression && *compression) spec.attribute("compression", compression);
    if (!out->open(path, spec) || !out->write_image(type_of(pixel_type), pixels) || !out->close())
      return fail(error, n, "cannot write the image: " + out->geterror());
    return 0;
  } catch (const std::exception& e) {
    return fail(error, n, std::string("cannot write the image: ") + e.what());
  }
}

int srgb_to_linear(float* rgba, std::size_t pixels, char* error, std::size_t n) {
  try {
    static OIIO::ColorConfig config;
    auto processor = config.createColorProcessor("sRGB", "linear");
    if (!processor) return fail(error, n, "OpenImageIO has no sRGB to linear conversion");
    if (pixels == 0) return 0;
    if (pixels > kMaxPixels) return fail(error, n, "too many pixels to convert");
    processor->apply(rgba, int(pixels), 1, 4, sizeof(float), 4 * sizeof(float), OIIO::stride_t(pixels) * 4 * sizeof(float));
    return 0;
  } catch (const std::exception& e) {
    return fail(error, n, std::string("sRGB to linear: ") + e.what());
  }
}

const KilnImageIoApi kApi = {kiln::image_io::kKilnImageIoVersion, read_file, read_memory, free_image, write_file,
                             srgb_to_linear};

}  // namespace

extern "C" __attribute__((visibility("default"))) const KilnImageIoApi* kiln_imageio_api_v1() { return &kApi; }
