// kiln/bake/scene_atlas.h — the atlas of a scene's lightmapped instances, and the scene updates that
// carry it into the output .glb. Shared by `kiln atlas` and `kiln bake`.
#pragma once

#include <cstddef>
#include <vector>

#include "kiln/atlas/atlas.h"
#include "kiln/core/result.h"
#include "kiln/scene/save.h"
#include "kiln/scene/scene.h"

namespace kiln::bake {

struct SceneAtlas {
  atlas::Atlas atlas;
  std::vector<std::size_t> instance_of_mesh;  // atlas mesh m is scene instance instance_of_mesh[m]
};

// Every instance with `lightmapped` set goes into the atlas, with its extras.kiln.scale as texel scale.
// A bad_input error is prefixed with the scene's file name.
Result<SceneAtlas> build_scene_atlas(const scene::Scene& scene, const atlas::AtlasOptions& options);

// TEXCOORD_1 and page of every atlas mesh, for scene::save_glb; `info` gets the root extras.kiln.atlas.
std::vector<scene::InstanceUpdate> atlas_updates(const SceneAtlas& scene_atlas);
scene::AtlasInfo atlas_info(const atlas::Atlas& atlas);

}  // namespace kiln::bake
