// The atlas of a scene's lightmapped instances (see kiln/bake/scene_atlas.h).
#include "kiln/bake/scene_atlas.h"

namespace kiln::bake {

Result<SceneAtlas> build_scene_atlas(const scene::Scene& s, const atlas::AtlasOptions& options) {
  std::vector<atlas::MeshInput> meshes;
  SceneAtlas out;
  for (std::size_t i = 0; i < s.instances.size(); ++i) {
    const auto& inst = s.instances[i];
    if (!inst.lightmapped) continue;
    meshes.push_back({inst.positions, inst.indices, inst.lightmap_scale});
    out.instance_of_mesh.push_back(i);
  }
  auto built = atlas::build_atlas(meshes, options);
  if (!built) {
    Error e = built.error();
    if (e.code == ErrorCode::bad_input) e.message = s.path.string() + ": " + e.message;
    return e;
  }
  out.atlas = std::move(*built);
  return out;
}

std::vector<scene::InstanceUpdate> atlas_updates(const SceneAtlas& sa) {
  std::vector<scene::InstanceUpdate> updates;
  for (std::size_t m = 0; m < sa.atlas.meshes.size(); ++m) {
    const auto& mesh = sa.atlas.meshes[m];
    scene::InstanceUpdate u;
    u.instance = sa.instance_of_mesh[m];
    u.vertex_ref = mesh.vertex_ref;
    u.uv1 = mesh.uv;
    u.indices = mesh.indices;
    u.page = mesh.page;
    updates.push_back(std::move(u));
  }
  return updates;
}

scene::AtlasInfo atlas_info(const atlas::Atlas& a) {
  return scene::AtlasInfo{a.width, a.height, a.pages, a.texel_density, a.padding};
}

}  // namespace kiln::bake
