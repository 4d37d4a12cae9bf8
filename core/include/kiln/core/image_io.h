// kiln/core/image_io.h — reading and writing image files (PNG, JPEG, HDR, EXR, …) through OpenImageIO,
// loaded on first use.
//
// OpenImageIO drags in some 260 shared libraries, all bound at start-up (Debian links them BIND_NOW):
// a program linked to it spends ~0.2 s before main() on this project's machine, against ~0.01 s for all
// of kiln's other dependencies together. Most kiln commands never touch an image (`kiln atlas` without
// --debug-image, `kiln info`, most tests), so OpenImageIO lives in a plugin, libkiln_imageio.so (built
// from core/plugin/), that the first call here loads with dlopen(). It is $KILN_IMAGEIO_PLUGIN (a path
// to the file) when that is set, and otherwise the first that loads of
//   1. beside the running executable, as installed: <bindir>/../<libdir>/kiln/libkiln_imageio.so,
//   2. where the build put it (the build tree, or for a consumer of the installed package, its install
//      prefix), compiled in as KILN_IMAGEIO_PLUGIN_PATH by the kiln::core target,
//   3. libkiln_imageio.so by the dynamic loader's own search (LD_LIBRARY_PATH, system directories).
// When none loads, every call returns an internal error naming the places tried.
//
// This header is the whole of kiln::core's part (header-only, as DESIGN.md wants for atlas and probes);
// the plugin's side of the C interface is `kiln_imageio_api_v1` below.
#pragma once

#include <dlfcn.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "kiln/core/result.h"

// --- the plugin's C interface (stable within one build of kiln) -----------------------------------------
extern "C" {
struct KilnImageIoImage {
  int width, height, channels;
  float* pixels;  // width × height × channels, row-major, top row first; malloc()ed by the plugin
};
enum KilnImageIoType { kiln_imageio_uint8 = 0, kiln_imageio_half = 1, kiln_imageio_float = 2 };
struct KilnImageIoApi {
  int version;  // kKilnImageIoVersion
  // Each returns 0 on success, or writes a one-line reason (no file name) into `error` (`n` bytes).
  int (*read_file)(const char* path, KilnImageIoImage* out, char* error, std::size_t n);
  // `name` carries the format in its extension ("memory.png"); `unassociated_alpha` keeps colour
  // unpremultiplied.
  int (*read_memory)(const void* data, std::size_t size, const char* name, int unassociated_alpha,
                     KilnImageIoImage* out, char* error, std::size_t n);
  void (*free_image)(KilnImageIoImage* image);
  // `pixels` are `pixel_type` (uint8 or float), `channels` per pixel; the file is written as `file_type`
  // in the format its extension names, with `compression` ("" for the format's default).
  int (*write_file)(const char* path, int width, int height, int channels, int pixel_type, const void* pixels,
                    int file_type, const char* compression, char* error, std::size_t n);
  // sRGB-encoded RGBA floats (4 per pixel) to linear, in place, alpha untouched.
  int (*srgb_to_linear)(float* rgba, std::size_t pixels, char* error, std::size_t n);
};
// The symbol the plugin exports: returns its table.
typedef const KilnImageIoApi* (*KilnImageIoEntry)();
}

namespace kiln::image_io {

inline constexpr int kKilnImageIoVersion = 1;
inline constexpr const char* kPluginFile = "libkiln_imageio.so";
inline constexpr const char* kEntrySymbol = "kiln_imageio_api_v1";

enum class Type { uint8, half, float32 };

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width × height × channels, row-major, top row first
};

namespace detail {

struct Loaded {
  const KilnImageIoApi* api = nullptr;
  std::string error;  // why it did not load
};

inline std::string executable_dir() {
  std::error_code ec;
  auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

// The places tried, in order (see the header comment).
inline std::vector<std::string> plugin_candidates() {
  if (const char* env = std::getenv("KILN_IMAGEIO_PLUGIN"); env && *env) return {env};
  std::vector<std::string> paths;
#ifdef KILN_IMAGEIO_PLUGIN_FROM_BINDIR
  if (auto dir = executable_dir(); !dir.empty()) paths.push_back(dir + "/" KILN_IMAGEIO_PLUGIN_FROM_BINDIR);
#endif
#ifdef KILN_IMAGEIO_PLUGIN_PATH
  paths.push_back(KILN_IMAGEIO_PLUGIN_PATH);
#endif
  paths.push_back(kPluginFile);  // the loader's own search (LD_LIBRARY_PATH, system directories)
  return paths;
}

inline Loaded load() {
  Loaded r;
  std::string tried;
  for (const std::string& path : plugin_candidates()) {
    const bool bare = path.find('/') == std::string::npos;
    if (!bare && ::access(path.c_str(), R_OK) != 0) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept for the process's lifetime
    if (!handle) {
      const char* why = ::dlerror();
      tried += (tried.empty() ? "" : ", ") + path + (bare ? "" : std::string(" (") + (why ? why : "?") + ")");
      continue;
    }
    auto entry = reinterpret_cast<KilnImageIoEntry>(::dlsym(handle, kEntrySymbol));
    const KilnImageIoApi* api = entry ? entry() : nullptr;
    if (!api || api->version != kKilnImageIoVersion) {
      tried += (tried.empty() ? "" : ", ") + path + " (not this kiln's image plugin)";
      continue;
    }
    r.api = api;
    return r;
  }
  r.error = std::string("cannot load kiln's image plugin ") + kPluginFile + " (tried " + tried +
            "); set KILN_IMAGEIO_PLUGIN to its path";
  return r;
}

inline const Loaded& loaded() {
  static const Loaded l = load();  // thread-safe, once
  return l;
}

inline Result<Image> take(KilnImageIoImage& im) {
  Image out;
  out.width = im.width, out.height = im.height, out.channels = im.channels;
  out.pixels.assign(im.pixels, im.pixels + std::size_t(im.width) * std::size_t(im.height) * std::size_t(im.channels));
  loaded().api->free_image(&im);
  return out;
}

}  // namespace detail

// Whether the plugin loads (and why not, in `why`).
inline bool available(std::string* why = nullptr) {
  const auto& l = detail::loaded();
  if (!l.api && why) *why = l.error;
  return l.api != nullptr;
}

// A whole image file as float pixels. Errors: ErrorCode::bad_input with the reason alone (the caller
// names the file), or ErrorCode::internal when the plugin is missing.
inline Result<Image> read_file(const std::filesystem::path& path) {
  const auto& l = detail::loaded();
  if (!l.api) return Error{ErrorCode::internal, l.error};
  KilnImageIoImage im{};
  char error[512] = "";
  if (l.api->read_file(path.c_str(), &im, error, sizeof error) != 0) return Error{ErrorCode::bad_input, error};
  return detail::take(im);
}

// An encoded image in memory; `name` names its format by its extension ("memory.png").
inline Result<Image> read_memory(const void* data, std::size_t size, const char* name, bool unassociated_alpha) {
  const auto& l = detail::loaded();
  if (!l.api) return Error{ErrorCode::internal, l.error};
  KilnImageIoImage im{};
  char error[512] = "";
  if (l.api->read_memory(data, size, name, unassociated_alpha ? 1 : 0, &im, error, sizeof error) != 0)
    return Error{ErrorCode::bad_input, error};
  return detail::take(im);
}

namespace detail {
inline Result<void> write(const std::filesystem::path& path, int width, int height, int channels, int pixel_type,
                          const void* pixels, Type file_type, const char* compression) {
  const auto& l = loaded();
  if (!l.api) return Error{ErrorCode::internal, l.error};
  char error[512] = "";
  if (l.api->write_file(path.c_str(), width, height, channels, pixel_type, pixels, int(file_type), compression, error,
                        sizeof error) != 0)
    return Error{ErrorCode::io, error};
  return {};
}
}  // namespace detail

// Writes `channels` × width × height pixels (8-bit or float) as `file_type`, in the format the path's
// extension names. Errors: ErrorCode::io with the reason alone.
inline Result<void> write_file(const std::filesystem::path& path, int width, int height, int channels,
                               const std::uint8_t* pixels, Type file_type = Type::uint8, const char* compression = "") {
  return detail::write(path, width, height, channels, kiln_imageio_uint8, pixels, file_type, compression);
}
inline Result<void> write_file(const std::filesystem::path& path, int width, int height, int channels,
                               const float* pixels, Type file_type, const char* compression = "") {
  return detail::write(path, width, height, channels, kiln_imageio_float, pixels, file_type, compression);
}

// sRGB-encoded RGBA floats (4 per pixel) to linear in place, alpha left as it is: OpenImageIO's colour
// processor.
inline Result<void> srgb_to_linear(float* rgba, std::size_t pixels) {
  const auto& l = detail::loaded();
  if (!l.api) return Error{ErrorCode::internal, l.error};
  char error[512] = "";
  if (l.api->srgb_to_linear(rgba, pixels, error, sizeof error) != 0) return Error{ErrorCode::internal, error};
  return {};
}

}  // namespace kiln::image_io
