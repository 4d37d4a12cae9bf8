// load_scene(): checks the path, sniffs the content and hands it to the right reader.
#include "kiln/scene/load.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "loaders.h"

namespace kiln::scene {

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kMaxSceneFileBytes = std::uint64_t(4) << 30;  // GLB's own limit

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace

Result<Scene> load_scene(const fs::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  std::error_code ec;
  auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return bad_input(file, "no such file");
  if (fs::is_directory(status)) return bad_input(file, "is a directory, not a scene file");
  if (!fs::is_regular_file(status)) return bad_input(file, "is not a regular file");

  const std::string ext = lower_extension(path);
  if (ext != ".gltf" && ext != ".glb" && ext != ".obj") {
    return bad_input(
        file, "unsupported file extension '" + path.extension().string() + "' (kiln reads .gltf, .glb and .obj)");
  }
  auto size = fs::file_size(path, ec);
  if (ec) return bad_input(file, "cannot read: " + ec.message());
  if (size == 0) return bad_input(file, "file is empty (0 bytes)");
  if (size > kMaxSceneFileBytes) return bad_input(file, "file is larger than 4 GiB");

  if (ext == ".obj") return detail::load_obj(path, options);

  std::vector<unsigned char> bytes(size);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) {
      return bad_input(file, "cannot read the file");
    }
  }
  const bool has_glb_magic = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  std::vector<Diagnostic> sniffed;
  if (ext == ".glb" && !has_glb_magic) {
    auto first = std::find_if(bytes.begin(), bytes.end(), [](unsigned char c) { return !std::isspace(c); });
    if (first == bytes.end() || *first != '{') {
      return bad_input(file, "not a binary glTF file (no 'glTF' magic number) and not JSON either");
    }
    sniffed.push_back({"wrong_extension", "the file holds JSON glTF despite its .glb extension; read as .gltf"});
  } else if (ext == ".gltf" && has_glb_magic) {
    sniffed.push_back({"wrong_extension", "the file holds binary glTF despite its .gltf extension; read as .glb"});
  }
  auto scene = detail::load_gltf(path, bytes, has_glb_magic, options);
  if (scene) scene->warnings.insert(scene->warnings.begin(), sniffed.begin(), sniffed.end());
  return scene;
}

}  // namespace kiln::scene
