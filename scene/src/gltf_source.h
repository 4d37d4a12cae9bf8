// Private to kiln::scene: the parsed glTF document a Scene keeps so saving can preserve it.
#pragma once

#include <filesystem>

#include <tiny_gltf.h>

#include "kiln/scene/scene.h"

namespace kiln::scene {

struct GltfSource {
  // As parsed, except that every image that came from a data URI or an external file holds its encoded
  // bytes in `image` (tinygltf's as-is mode); images that were missing keep only their URI.
  tinygltf::Model model;
  std::filesystem::path base_dir;  // where relative URIs were resolved
};

}  // namespace kiln::scene
