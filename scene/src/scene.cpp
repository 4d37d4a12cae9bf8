// Small helpers of the scene model.
#include "kiln/scene/scene.h"

#include <cstdio>
#include <sstream>

#include "loaders.h"

namespace kiln::scene {

Bounds Scene::bounds() const {
  Bounds b;
  for (const auto& inst : instances)
    for (const auto& p : inst.positions) b.extend(glm::dvec3(p));
  return b;
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  for (const auto& inst : instances) n += inst.triangle_count();
  return n;
}

std::string_view to_string(AlphaMode mode) {
  switch (mode) {
    case AlphaMode::opaque: return "OPAQUE";
    case AlphaMode::mask: return "MASK";
    case AlphaMode::blend: return "BLEND";
  }
  return "?";
}

std::string_view to_string(LightType type) {
  switch (type) {
    case LightType::point: return "point";
    case LightType::spot: return "spot";
    case LightType::directional: return "directional";
  }
  return "?";
}

std::string_view to_string(SourceFormat format) {
  switch (format) {
    case SourceFormat::gltf: return "glTF";
    case SourceFormat::glb: return "GLB";
    case SourceFormat::obj: return "OBJ";
  }
  return "?";
}

namespace detail {

Material default_material() {
  Material mat;
  mat.name = "kiln_default";
  mat.base_color = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
  mat.metallic = 0.0f;
  return mat;
}

std::string first_line(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) return line;
  }
  return {};
}

std::string format_vec3(double x, double y, double z) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", x, y, z);
  return buf;
}
}  // namespace detail

}  // namespace kiln::scene
