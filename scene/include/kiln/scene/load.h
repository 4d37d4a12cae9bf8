// kiln/scene/load.h — reading scenes: glTF 2.0 (.gltf with embedded or external buffers and images,
// .glb) and Wavefront OBJ + MTL.
//
// Every failure is an Error with ErrorCode::bad_input and one line naming the file and the problem; the
// loader never crashes, hangs or returns NaN positions. Problems it can live with (a missing image, an
// emissive factor outside glTF's range, a primitive of lines) become Scene::warnings.
#pragma once

#include <filesystem>

#include "kiln/core/progress.h"
#include "kiln/core/result.h"
#include "kiln/scene/scene.h"

namespace kiln::scene {

struct LoadOptions {
  bool decode_images = true;  // decode base colour and emissive images (false: only check they exist)
  bool decode_normal_maps = false;  // and normal maps, linear (the runtime shades with them; a bake does not)
  ProgressFn progress;        // stage "load", fraction over the images decoded; may be empty
};

// Picks the reader by extension (.gltf, .glb, .obj; case-insensitive). A .gltf that holds binary glTF or
// a .glb that holds JSON is read for what it is, with a warning.
Result<Scene> load_scene(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace kiln::scene
