// Private to kiln::scene: the format readers behind load_scene().
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "kiln/core/result.h"
#include "kiln/scene/load.h"
#include "kiln/scene/scene.h"

namespace kiln::scene::detail {

// `bytes` is the whole file; `binary` says whether it holds GLB (sniffed, not guessed from the extension).
Result<Scene> load_gltf(const std::filesystem::path& path, const std::vector<unsigned char>& bytes, bool binary,
                        const LoadOptions& options);

Result<Scene> load_obj(const std::filesystem::path& path, const LoadOptions& options);

// Decodes an encoded image (PNG, JPEG, ... whatever OpenImageIO reads) into linear RGBA floats; with
// `srgb` the colour channels are converted from sRGB. `file` and `what` name it in the error message.
Result<Image> decode_image(const unsigned char* data, std::size_t size, bool srgb, const std::string& file,
                           const std::string& what);

// The material of primitives that have none. glTF's default material is a white metal, which bakes
// black; lightmappers use a light grey dielectric instead.
Material default_material();

// The first non-empty line of a (multi-line) parser message, trailing blanks removed.
std::string first_line(const std::string& text);

// "(x, y, z)" with %g, for messages.
std::string format_vec3(double x, double y, double z);

}  // namespace kiln::scene::detail
