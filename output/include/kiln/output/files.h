// Writing command outputs so that no interrupted or failed run leaves a file that looks complete: every
// file is written under a temporary name and renamed when whole; a bake's files are staged in a hidden
// folder inside the output directory and moved into place at the end, the manifest last.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "kiln/core/result.h"

namespace kiln::output {

Result<void> write_text(const std::filesystem::path& path, const std::string& text);
// An 8-bit RGB image (row-major, 3 bytes per pixel) as PNG through OpenImageIO.
Result<void> write_png(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& rgb);
// A float RGB image (row-major, 3 floats per pixel) as OpenEXR: R, G, B in 32-bit float, ZIP.
Result<void> write_exr(const std::filesystem::path& path, int width, int height, const std::vector<float>& rgb);

class StagedDirectory {
 public:
  // Creates `dir` if needed and the staging folder inside it.
  static Result<StagedDirectory> open(const std::filesystem::path& dir);
  StagedDirectory(StagedDirectory&&) noexcept;
  StagedDirectory& operator=(StagedDirectory&&) = delete;
  ~StagedDirectory();  // removes the staging folder with whatever is left in it

  // Where to write `name` now.
  std::filesystem::path staged(const std::string& name) const { return staging_ / name; }
  // Moves every staged file into the directory, `last` (the manifest) after all the others.
  Result<void> commit(const std::string& last);

 private:
  StagedDirectory(std::filesystem::path dir, std::filesystem::path staging)
      : dir_(std::move(dir)), staging_(std::move(staging)) {}
  std::filesystem::path dir_, staging_;
};

// 64-bit FNV-1a of a file's bytes, as 16 hex digits; empty when the file cannot be read.
std::string file_hash(const std::filesystem::path& path);

}  // namespace kiln::output
