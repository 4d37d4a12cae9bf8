// kiln/scene/scene.h — the scene model: no more than baking needs.
//
// A Scene is what every later stage works on: each (node, primitive) with triangles becomes an Instance
// whose vertices are already in world space (metres, +Y up, counter-clockwise front faces), plus the
// materials, the decoded base colour / emissive images and the punctual lights. Loading keeps the parsed
// glTF document (GltfSource) so that saving can write everything we did not touch back unchanged.
// Units follow docs/formats.md "Units and conventions": light values are taken at face value.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace kiln::scene {

enum class AlphaMode { opaque, mask, blend };
enum class WrapMode { repeat, clamp_to_edge, mirrored_repeat };
enum class LightType { point, spot, directional };
enum class SourceFormat { gltf, glb, obj };

// A decoded image: linear RGBA floats, row 0 is the top row (glTF v = 0), texels[y * width + x].
// Colour channels of base colour and emissive images are converted from sRGB to linear; alpha is linear.
struct Image {
  std::string name;
  std::string source;  // the URI or "bufferView N": for messages
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> texels;  // empty when the image was missing (a warning says so) or not decoded
};

struct TextureRef {
  int image = -1;    // index into Scene::images; -1: no texture
  int texcoord = 0;  // which TEXCOORD_n set the texture reads
  WrapMode wrap_s = WrapMode::repeat;
  WrapMode wrap_t = WrapMode::repeat;
  bool valid() const { return image >= 0; }
};

struct Material {
  std::string name;
  int gltf_index = -1;         // the glTF material it came from; -1 for kiln's default or an OBJ material
  glm::vec4 base_color{1.0f};  // linear RGBA factor, multiplied by base_color_texture
  TextureRef base_color_texture;
  float metallic = 1.0f;  // glTF's defaults
  float roughness = 1.0f;
  glm::vec3 emissive{0.0f};     // linear radiance: emissiveFactor × KHR_materials_emissive_strength
  TextureRef emissive_texture;  // multiplies `emissive`
  TextureRef normal_texture;    // glTF normalTexture: tangent-space normals, linear (the runtime reads it)
  float normal_scale = 1.0f;    // its scale (x and y of the tangent-space normal)
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;  // MASK only: texels with alpha below it are holes
  bool double_sided = false;  // emissive triangles emit from both faces when set

  // Diffuse albedo factor (textures aside): baseColor × (1 − metallic).
  glm::vec3 albedo() const { return glm::vec3(base_color) * (1.0f - metallic); }
  bool emits() const { return emissive.x > 0.0f || emissive.y > 0.0f || emissive.z > 0.0f; }
};

// KHR_lights_punctual, in world space.
struct Light {
  std::string name;
  LightType type = LightType::point;
  glm::vec3 color{1.0f};          // linear RGB
  float intensity = 1.0f;         // point/spot: candela-like I; directional: lux-like E
  float range = 0.0f;             // metres; 0 = infinite
  float inner_cone_angle = 0.0f;  // radians, spot only
  float outer_cone_angle = 0.78539816f;
  glm::vec3 position{0.0f};                // point and spot
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit, the way the light travels (the node's −Z)
  int node = -1;
  bool mixed = false;  // extras.kiln.mixed: its direct light goes to a shadowmask, not into E (kiln::bake)
};

struct Instance {
  std::string name;    // "<node name>/<primitive>" or "<OBJ group>/<material>"
  int node = -1;       // glTF node; -1 for OBJ
  int mesh = -1;       // glTF mesh; -1 for OBJ
  int primitive = -1;  // index of the primitive in the glTF mesh
  int material = 0;    // index into Scene::materials, always valid
  glm::dmat4 local_to_world{1.0};
  std::vector<glm::vec3> positions;    // world space, metres; one per vertex of the source primitive
  std::vector<glm::vec3> normals;      // world space, unit; empty when the source has none
  std::vector<glm::vec2> uv0;          // TEXCOORD_0; empty when the source has none
  std::vector<glm::vec2> uv1;          // TEXCOORD_1 (lightmap UVs in a baked scene.glb); often empty
  std::vector<std::uint32_t> indices;  // triangle list (strips and fans expanded), CCW front faces
  bool lightmapped = true;             // false when extras.kiln.lightmap is false on the node or an ancestor
  float lightmap_scale = 1.0f;         // extras.kiln.scale: texel density multiplier (product over ancestors)
  bool mirrored = false;               // det(local_to_world) < 0: the winding was reversed when loading
  int lightmap_page = -1;              // the primitive's extras.kiln.page (set by the bake); -1 when absent

  std::size_t triangle_count() const { return indices.size() / 3; }
};

// A probe placed in the scene: a node with extras.kiln.probe = true (an irradiance probe) or
// extras.kiln.reflection_probe = true (a reflection probe), at the node's world origin.
struct ProbeNode {
  std::string name;
  int node = -1;
  glm::vec3 position{0.0f};
  bool reflection = false;
};

// A glTF perspective camera in world space (it looks down the node's −Z, +Y up).
struct Camera {
  std::string name;
  int node = -1;
  glm::vec3 position{0.0f};
  glm::vec3 forward{0.0f, 0.0f, -1.0f};  // unit
  glm::vec3 up{0.0f, 1.0f, 0.0f};        // unit, orthogonal to forward
  float yfov = 0.8f;                     // vertical field of view, radians
  float znear = 0.01f;
};

struct Bounds {
  glm::dvec3 min{std::numeric_limits<double>::infinity()};
  glm::dvec3 max{-std::numeric_limits<double>::infinity()};

  bool empty() const { return !(min.x <= max.x); }
  void extend(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  glm::dvec3 size() const { return empty() ? glm::dvec3(0.0) : max - min; }
};

// A problem that does not stop loading. `code` is stable for tests and tools: missing_image,
// emissive_out_of_range, skipped_primitive, invalid_normals, unsupported_extension, obj_warning, ...
struct Diagnostic {
  std::string code;
  std::string message;
};

struct GltfSource;  // the parsed glTF document (private to kiln::scene), kept for saving

struct Scene {
  std::filesystem::path path;                // the file it was loaded from
  std::vector<std::filesystem::path> files;  // it and every file it references that was read (buffers,
                                             // images, material libraries): what a re-bake depends on
  SourceFormat format = SourceFormat::gltf;
  std::vector<Instance> instances;
  std::vector<Material> materials;
  std::vector<Image> images;
  std::vector<Light> lights;
  std::vector<ProbeNode> probe_nodes;
  std::vector<Camera> cameras;  // perspective cameras in node order (orthographic ones are skipped)
  std::vector<Diagnostic> warnings;
  std::shared_ptr<const GltfSource> gltf;  // null for OBJ

  Bounds bounds() const;
  std::size_t triangle_count() const;
};

std::string_view to_string(AlphaMode mode);
std::string_view to_string(LightType type);
std::string_view to_string(SourceFormat format);

}  // namespace kiln::scene
