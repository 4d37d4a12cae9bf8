// kiln/scene/save.h — writing a scene as .glb with the lightmap UVs the atlas made.
//
// The output is the input document with, for every updated instance, the primitive rewritten over the new
// vertices (every attribute the source had, copied through vertex_ref, plus TEXCOORD_1 and the page in
// extras.kiln.page). Everything else — materials, textures, samplers, animations, skins, cameras, lights,
// extras and unknown extensions — is written back unchanged. External buffers and images are embedded so
// the .glb stands alone. A node whose mesh other nodes share gets its own copy of the mesh. An OBJ scene
// is written as a new glTF document. The file is written under a temporary name and renamed when whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/result.h"
#include "kiln/scene/scene.h"

namespace kiln::scene {

// The new vertices of one instance, e.g. after cutting it into charts split vertices along seams.
struct InstanceUpdate {
  std::size_t instance = 0;               // index into Scene::instances
  std::vector<std::uint32_t> vertex_ref;  // per new vertex: the instance vertex whose attributes it copies
  std::vector<glm::vec2> uv1;             // per new vertex: lightmap UV in [0, 1] (TEXCOORD_1)
  std::vector<std::uint32_t> indices;     // triangle list over the new vertices, same winding as Instance
  int page = 0;                           // atlas page, written to the primitive's extras.kiln.page
};

// Written to the root's extras.kiln.atlas.
struct AtlasInfo {
  int width = 0;
  int height = 0;
  int pages = 0;
  double texel_density = 0.0;  // texels per metre
  int padding = 0;             // texels
};

// One page's lightmap files, named on every primitive of the page as extras.kiln.lightmap.
struct PageLightmap {
  std::string file;      // the preferred file, relative to the .glb
  std::string encoding;  // of `file`: "exr", "rgbm", "rgbd", "ktx2"
  double range = 0.0;    // rgbm and rgbd: the largest value they hold (0: not written)
  std::vector<std::pair<std::string, std::string>> files;  // every encoding written: (encoding, file)
  std::string shadowmask;  // the mixed lights' shadowmask PNG, relative to the .glb; empty: none
  // Embedded in the .glb: a PNG becomes a glTF image and texture (extras.kiln.lightmap.texture), anything
  // else a buffer view (extras.kiln.lightmap.bufferView, with mimeType).
  std::vector<std::uint8_t> embedded;
  std::string embedded_mime_type;  // "image/png", "image/ktx2"
};

struct SaveOptions {
  std::optional<AtlasInfo> atlas;
  std::vector<PageLightmap> lightmaps;  // per page; empty: none named
  std::string generator = "kiln";  // asset.generator of a document kiln creates (OBJ input)
};

Result<void> save_glb(const Scene& scene, std::span<const InstanceUpdate> updates, const std::filesystem::path& output,
                      const SaveOptions& options = {});

}  // namespace kiln::scene
