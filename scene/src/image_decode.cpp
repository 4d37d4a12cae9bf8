// Image decoding from memory with OpenImageIO (through kiln/core/image_io.h), to linear RGBA
// float. The sRGB → linear conversion is OpenImageIO's own colour processor; alpha is left linear, as
// glTF 2.0 §3.9.2 says.
#include <unistd.h>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>

#include "kiln/core/image_io.h"

#include "loaders.h"

namespace kiln::scene::detail {

namespace {

// OpenImageIO picks its reader by file extension; name the memory buffer after its magic number.
const char* name_for_magic(const unsigned char* d, std::size_t n) {
  auto starts = [&](const char* magic, std::size_t len) { return n >= len && std::memcmp(d, magic, len) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8)) return "memory.png";
  if (starts("\xff\xd8\xff", 3)) return "memory.jpg";
  if (starts("BM", 2)) return "memory.bmp";
  if (starts("GIF8", 4)) return "memory.gif";
  if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return "memory.hdr";
  if (starts("\x76\x2f\x31\x01", 4)) return "memory.exr";
  if (n >= 12 && std::memcmp(d, "RIFF", 4) == 0 && std::memcmp(d + 8, "WEBP", 4) == 0) return "memory.webp";
  return nullptr;
}

// libpng reports some failures straight to stderr (its default handler, before OpenImageIO installs its
// own), which would break the one-line error contract: hold stderr in a temporary file while decoding.
// OpenImageIO's own error text still reaches the message.
class QuietStderr {
 public:
  QuietStderr() : lock_(mutex()) {
    std::fflush(stderr);
    tmp_ = std::tmpfile();
    if (tmp_) {
      saved_ = ::dup(STDERR_FILENO);
      if (saved_ >= 0) ::dup2(::fileno(tmp_), STDERR_FILENO);
    }
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
    if (tmp_) std::fclose(tmp_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::FILE* tmp_ = nullptr;
  int saved_ = -1;
};

}  // namespace

Result<Image> decode_image(const unsigned char* data, std::size_t size, bool srgb, const std::string& file,
                           const std::string& what) {
  const char* name = name_for_magic(data, size);
  if (!name)
    return bad_input(file, what + ": not an image format kiln can decode (PNG, JPEG, BMP, GIF, HDR, EXR, WebP)");
  Result<image_io::Image> decoded = Error{};
  {
    QuietStderr quiet;
    decoded = image_io::read_memory(data, size, name, true);  // glTF alpha is straight: keep colour unpremultiplied
  }
  if (!decoded) {
    const Error& e = decoded.error();
    return e.code == ErrorCode::bad_input ? bad_input(file, what + ": " + e.message) : e;
  }
  const int w = decoded->width, h = decoded->height, nch = decoded->channels;
  const std::vector<float>& pixels = decoded->pixels;
  Image img;
  img.width = w;
  img.height = h;
  img.texels.resize(std::size_t(w) * h);
  for (std::size_t i = 0; i < img.texels.size(); ++i) {
    const float* p = &pixels[i * nch];
    glm::vec4 t;
    switch (nch) {
      case 1: t = glm::vec4(p[0], p[0], p[0], 1.0f); break;
      case 2: t = glm::vec4(p[0], p[0], p[0], p[1]); break;
      case 3: t = glm::vec4(p[0], p[1], p[2], 1.0f); break;
      default: t = glm::vec4(p[0], p[1], p[2], p[3]); break;
    }
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(t[c])) t[c] = 0.0f;  // never let a NaN texel through
    }
    img.texels[i] = t;
  }
  if (srgb) {
    if (auto r = image_io::srgb_to_linear(&img.texels[0].x, img.texels.size()); !r) return r.error();
  }
  return img;
}

}  // namespace kiln::scene::detail
