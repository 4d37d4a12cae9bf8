// Image files (image_io.h) through the image module (image_codec.h), loaded on first use.
//
// Where the module is looked for, in order: next to the running executable as an install lays it out
// (KILN_MODULE_FROM_BIN, e.g. ../lib/kiln from bin/), then by name through the executable's RUNPATH,
// which linking kiln::core sets to the build tree's or the install tree's module folder.
#include <dlfcn.h>

#include <mutex>
#include <string>
#include <system_error>

#include "image_codec.h"

namespace kiln::image_io {

namespace {

namespace fs = std::filesystem;

struct Loaded {
  const detail::Codec* codec = nullptr;
  std::string why;  // when codec is null
};

// The codec of the module at `where` (a path, or a bare name for the loader's search), or why not.
const detail::Codec* open_module(const std::string& where, std::string& why) {
  void* handle = dlopen(where.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    why = e ? e : where + ": cannot be loaded";
    return nullptr;
  }
  auto entry = reinterpret_cast<detail::CodecEntry>(dlsym(handle, detail::kCodecEntry));
  const detail::Codec* codec = entry ? entry(detail::kCodecAbi) : nullptr;
  if (!codec) {
    why = where + ": not the image module of this kiln build";
    dlclose(handle);
  }
  return codec;
}

Loaded load() {
  Loaded out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path() / KILN_MODULE_FROM_BIN / detail::kModuleName;
    if (fs::exists(beside, ec) && (out.codec = open_module(beside.string(), out.why))) return out;
  }
  out.codec = open_module(detail::kModuleName, out.why);
  return out;
}

Result<const detail::Codec*> codec() {
  static std::once_flag once;
  static Loaded loaded;
  std::call_once(once, [] { loaded = load(); });
  if (!loaded.codec)
    return Error{ErrorCode::internal, std::string("kiln's image module (") + detail::kModuleName +
                                          ", which reads and writes PNG, JPEG and HDR files) is missing: " +
                                          loaded.why};
  return loaded.codec;
}

}  // namespace

Result<Image> read_file(const fs::path& path) {
  auto c = codec();
  if (!c) return c.error();
  return (*c)->read_file(path);
}

Result<Image> read_memory(const void* data, std::size_t size, const char* name, bool unassociated_alpha) {
  auto c = codec();
  if (!c) return c.error();
  return (*c)->read_memory(data, size, name, unassociated_alpha);
}

Result<void> write_png(const fs::path& path, int width, int height, int channels, const std::uint8_t* pixels) {
  auto c = codec();
  if (!c) return c.error();
  return (*c)->write_png(path, width, height, channels, pixels);
}

Result<void> srgb_to_linear(float* rgba, std::size_t pixels) {
  auto c = codec();
  if (!c) return c.error();
  return (*c)->srgb_to_linear(rgba, pixels);
}

}  // namespace kiln::image_io
