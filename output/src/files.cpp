// Output files written whole or not at all (output.h).
#include "kiln/output/files.h"

#include <unistd.h>
#include <algorithm>
#include <fstream>

#include "kiln/core/exr.h"
#include "kiln/core/image_io.h"

namespace kiln::output {

namespace fs = std::filesystem;

namespace {

// A temporary name beside `path`, with the same extension.
fs::path temporary_name(const fs::path& path) {
  return path.parent_path() / (".tmp-" + std::to_string(::getpid()) + "-" + path.filename().string());
}

Result<void> rename_into_place(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Error{ErrorCode::io, path.string() + ": cannot write the file: " + ec.message()};
  }
  return {};
}

}  // namespace

Result<void> write_text(const fs::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const fs::path tmp = temporary_name(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out || !(out << text) || !out.flush()) {
      fs::remove(tmp, ec);
      return Error{ErrorCode::io, path.string() + ": cannot write the file"};
    }
  }
  return rename_into_place(tmp, path);
}

namespace {

// `write(tmp)` writes the file under a temporary name, then it is renamed into place. The writers name
// the file they were given in their errors: the user is told `path`.
template <class Write>
Result<void> write_image(const fs::path& path, Write write) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const fs::path tmp = temporary_name(path);
  if (Result<void> r = write(tmp); !r) {
    fs::remove(tmp, ec);
    Error e = r.error();
    if (e.message.rfind(tmp.string(), 0) == 0) e.message.replace(0, tmp.string().size(), path.string());
    return e;
  }
  return rename_into_place(tmp, path);
}

}  // namespace

Result<void> write_png(const fs::path& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  return write_image(path, [&](const fs::path& tmp) { return image_io::write_png(tmp, width, height, 3, rgb.data()); });
}

Result<void> write_exr(const fs::path& path, int width, int height, const std::vector<float>& rgb) {
  return write_image(path, [&](const fs::path& tmp) {
    return exr::write_rgb(tmp, width, height, rgb, exr::PixelType::float32, exr::Compression::zip);
  });
}

Result<StagedDirectory> StagedDirectory::open(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    return Error{ErrorCode::io, dir.string() + ": exists and is not a directory"};
  fs::create_directories(dir, ec);
  const fs::path staging = dir / (".kiln-partial-" + std::to_string(::getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec) || ec)
    return Error{ErrorCode::io,
                 dir.string() + ": cannot create the output directory" + (ec ? ": " + ec.message() : "")};
  return StagedDirectory(dir, staging);
}

StagedDirectory::StagedDirectory(StagedDirectory&& other) noexcept
    : dir_(std::move(other.dir_)), staging_(std::move(other.staging_)) {
  other.staging_.clear();
}

StagedDirectory::~StagedDirectory() {
  if (staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

Result<void> StagedDirectory::commit(const std::string& last) {
  std::error_code ec;
  fs::remove(dir_ / last, ec);  // an old manifest must not vouch for a half-replaced directory
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(staging_, ec)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    if (f.filename() == last) continue;
    if (fs::is_directory(dir_ / f.filename(), ec)) fs::remove_all(dir_ / f.filename(), ec);  // e.g. old probes/
    fs::rename(f, dir_ / f.filename(), ec);
    if (ec) return Error{ErrorCode::io, (dir_ / f.filename()).string() + ": cannot write the file: " + ec.message()};
  }
  if (fs::exists(staging_ / last)) {
    fs::rename(staging_ / last, dir_ / last, ec);
    if (ec) return Error{ErrorCode::io, (dir_ / last).string() + ": cannot write the file: " + ec.message()};
  }
  return {};
}

std::string file_hash(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ std::uint8_t(buf[i])) * 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace kiln::output
