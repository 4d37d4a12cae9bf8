// glTF 2.0 reader: tinygltf parses the document (with our file callbacks and an image callback that only
// keeps the encoded bytes), then every accessor we use is checked (accessor.h) before the node hierarchy
// is flattened into world-space instances (glTF 2.0 §3.5 "Nodes and hierarchy", §3.7 "Meshes").
#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "accessor.h"
#include "gltf_source.h"
#include "loaders.h"

namespace kiln::scene::detail {

namespace fs = std::filesystem;

namespace {

// Extensions kiln reads, or that do not change geometry or the diffuse/emissive terms kiln bakes with.
const std::set<std::string> kSupportedRequired = {
    "KHR_mesh_quantization",     "KHR_lights_punctual",     "KHR_materials_emissive_strength",
    "KHR_materials_unlit",       "KHR_materials_ior",       "KHR_materials_specular",
    "KHR_materials_clearcoat",   "KHR_materials_sheen",     "KHR_materials_transmission",
    "KHR_materials_volume",      "KHR_texture_transform",   "KHR_materials_variants",
    "KHR_materials_iridescence", "KHR_materials_anisotropy"};

constexpr std::uint64_t kMaxExternalFileBytes = std::uint64_t(4) << 30;

bool fs_file_exists(const std::string& path, void*) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string fs_expand(const std::string& path, void*) { return path; }  // no shell expansion, ever

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (err) *err = "not a regular file";
    return false;
  }
  auto size = fs::file_size(path, ec);
  if (ec || size > kMaxExternalFileBytes) {
    if (err) *err = ec ? ec.message() : "file too large";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->resize(size);
  if (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
    if (err) *err = "read failed";
    return false;
  }
  if (user) static_cast<std::vector<fs::path>*>(user)->push_back(path);
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "kiln does not write files through tinygltf";
  return false;
}

// Keeps the encoded bytes; decoding happens later, only for the images kiln needs, with OpenImageIO.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

std::string describe_tinygltf_error(const std::string& err) {
  std::string line = first_line(err);
  if (line.empty()) return "unknown error";
  // "File not found : x.bin" → a sentence that says which kind of file.
  if (line.rfind("File not found", 0) == 0) {
    auto name = line.substr(line.find(':') + 1);
    name.erase(0, name.find_first_not_of(' '));
    return "buffer file '" + name + "' not found";
  }
  return line;
}

glm::dmat4 node_matrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());  // column-major, as glTF
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (node.translation.size() == 3) {
    t = glm::translate(glm::dmat4(1.0), glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (node.rotation.size() == 4) {
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);  // glTF: x, y, z, w
    double len = glm::length(q);
    if (len > 0.0 && std::isfinite(len)) r = glm::mat4_cast(q / len);
  }
  if (node.scale.size() == 3) {
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return t * r * s;
}

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

WrapMode wrap_mode(int gl) {
  switch (gl) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return WrapMode::clamp_to_edge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return WrapMode::mirrored_repeat;
    default: return WrapMode::repeat;
  }
}

double number_or(const tinygltf::Value& v, const char* key, double fallback) {
  if (!v.IsObject() || !v.Has(key)) return fallback;
  const auto& x = v.Get(key);
  return x.IsNumber() ? x.GetNumberAsDouble() : fallback;
}

// Per-node settings from extras.kiln, inherited down the hierarchy.
struct NodeSettings {
  bool lightmapped = true;
  double scale = 1.0;
};

class Builder {
 public:
  Builder(const tinygltf::Model& model, const std::string& file, Scene& scene)
      : m_(model), file_(file), scene_(scene) {}

  Result<void> build();

 private:
  void warn(std::string code, std::string message) { scene_.warnings.push_back({std::move(code), std::move(message)}); }
  Result<TextureRef> texture_ref(int texture, int texcoord, const std::string& where);
  Result<void> build_materials();
  Result<void> visit(int root);
  Result<void> add_node(int index, const glm::dmat4& world, const NodeSettings& settings);
  void add_camera(int index, const glm::dmat4& world);
  Result<void> add_primitive(int node, int mesh, int p, const glm::dmat4& world, const NodeSettings& settings);
  Result<void> add_light(int node, const glm::dmat4& world);
  int default_material();

  const tinygltf::Model& m_;
  const std::string& file_;
  Scene& scene_;
  std::vector<char> visited_;
  int default_material_ = -1;
};

Result<TextureRef> Builder::texture_ref(int texture, int texcoord, const std::string& where) {
  TextureRef ref;
  if (texture < 0) return ref;
  if (std::size_t(texture) >= m_.textures.size()) {
    return bad_input(file_, where + " refers to texture " + std::to_string(texture) + ", which does not exist");
  }
  const auto& tex = m_.textures[texture];
  if (tex.source < 0) {
    warn("unsupported_texture", where + ": texture " + std::to_string(texture) +
                                    " has no image kiln can read (only an extension source); ignored");
    return ref;
  }
  if (std::size_t(tex.source) >= m_.images.size()) {
    return ref;  // build() has warned about this texture's missing image
  }
  ref.image = tex.source;
  ref.texcoord = texcoord;
  if (tex.sampler >= 0) {
    if (std::size_t(tex.sampler) >= m_.samplers.size()) {
      return bad_input(file_, "texture " + std::to_string(texture) + " refers to sampler " +
                                  std::to_string(tex.sampler) + ", which does not exist");
    }
    ref.wrap_s = wrap_mode(m_.samplers[tex.sampler].wrapS);
    ref.wrap_t = wrap_mode(m_.samplers[tex.sampler].wrapT);
  }
  return ref;
}

Result<void> Builder::build_materials() {
  for (std::size_t i = 0; i < m_.materials.size(); ++i) {
    const auto& gm = m_.materials[i];
    Material mat;
    mat.name = gm.name.empty() ? "material " + std::to_string(i) : gm.name;
    mat.gltf_index = int(i);
    std::string where = "material " + std::to_string(i) + " '" + mat.name + "'";
    const auto& pbr = gm.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) {
      mat.base_color = glm::vec4(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                 float(pbr.baseColorFactor[2]), float(pbr.baseColorFactor[3]));
    }
    mat.metallic = float(pbr.metallicFactor);
    mat.roughness = float(pbr.roughnessFactor);
    if (gm.emissiveFactor.size() == 3) {
      mat.emissive = glm::vec3(float(gm.emissiveFactor[0]), float(gm.emissiveFactor[1]), float(gm.emissiveFactor[2]));
    }
    if (glm::any(glm::greaterThan(mat.emissive, glm::vec3(1.0f)))) {
      warn("emissive_out_of_range",
           where + ": emissiveFactor " + format_vec3(mat.emissive.x, mat.emissive.y, mat.emissive.z) +
               " is outside glTF's [0, 1] (use KHR_materials_emissive_strength); taken at face value");
    }
    auto strength = gm.extensions.find("KHR_materials_emissive_strength");
    if (strength != gm.extensions.end()) {
      double s = number_or(strength->second, "emissiveStrength", 1.0);
      if (!std::isfinite(s) || s < 0.0) {
        warn("invalid_value", where + ": emissiveStrength is negative or not finite; using 1");
        s = 1.0;
      }
      mat.emissive *= float(s);
    }
    // Keep every factor finite and in range: a NaN here would reach every lightmap texel.
    auto sanitize = [&](float& v, float lo, float hi, const char* name) {
      if (!std::isfinite(v) || v < lo || v > hi) {
        float fixed = std::isfinite(v) ? std::clamp(v, lo, hi) : lo;
        warn("invalid_value", where + ": " + name + " " + std::to_string(v) + " clamped to " + std::to_string(fixed));
        v = fixed;
      }
    };
    for (int c = 0; c < 4; ++c) sanitize(mat.base_color[c], 0.0f, 1.0f, "baseColorFactor");
    sanitize(mat.metallic, 0.0f, 1.0f, "metallicFactor");
    sanitize(mat.roughness, 0.0f, 1.0f, "roughnessFactor");
    for (int c = 0; c < 3; ++c) sanitize(mat.emissive[c], 0.0f, 1.0e30f, "emissive");

    auto base = texture_ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, where);
    if (!base) return base.error();
    mat.base_color_texture = *base;
    auto emissive = texture_ref(gm.emissiveTexture.index, gm.emissiveTexture.texCoord, where);
    if (!emissive) return emissive.error();
    mat.emissive_texture = *emissive;
    auto normal = texture_ref(gm.normalTexture.index, gm.normalTexture.texCoord, where);
    if (!normal) return normal.error();
    mat.normal_texture = *normal;
    mat.normal_scale = std::isfinite(gm.normalTexture.scale) ? float(gm.normalTexture.scale) : 1.0f;

    if (gm.alphaMode == "MASK") {
      mat.alpha_mode = AlphaMode::mask;
    } else if (gm.alphaMode == "BLEND") {
      mat.alpha_mode = AlphaMode::blend;
    } else if (!gm.alphaMode.empty() && gm.alphaMode != "OPAQUE") {
      warn("invalid_value", where + ": unknown alphaMode '" + gm.alphaMode + "'; treated as OPAQUE");
    }
    mat.alpha_cutoff = float(gm.alphaCutoff);
    sanitize(mat.alpha_cutoff, 0.0f, 1.0f, "alphaCutoff");
    mat.double_sided = gm.doubleSided;
    scene_.materials.push_back(std::move(mat));
  }
  return {};
}

int Builder::default_material() {
  if (default_material_ < 0) {
    default_material_ = int(scene_.materials.size());
    scene_.materials.push_back(detail::default_material());
  }
  return default_material_;
}

Result<void> Builder::build() {
  scene_.images.resize(m_.images.size());
  for (std::size_t i = 0; i < m_.images.size(); ++i) {
    const auto& gi = m_.images[i];
    auto& img = scene_.images[i];
    img.name = gi.name;
    img.source = gi.bufferView >= 0 ? "bufferView " + std::to_string(gi.bufferView)
                 : gi.uri.empty()   ? "data URI"
                                    : gi.uri;
    if (gi.image.empty()) {
      warn("missing_image", "image " + std::to_string(i) + " '" + img.source +
                                "' could not be read (file missing or empty); materials that use it ignore it");
    }
  }
  for (std::size_t t = 0; t < m_.textures.size(); ++t) {
    int source = m_.textures[t].source;
    if (source >= 0 && std::size_t(source) >= m_.images.size()) {
      warn("missing_image", "texture " + std::to_string(t) + " '" + m_.textures[t].name + "' refers to image " +
                                std::to_string(source) + ", which does not exist; materials that use it ignore it");
    }
  }
  if (auto r = build_materials(); !r) return r;

  std::vector<int> roots;
  if (!m_.scenes.empty()) {
    int s = m_.defaultScene >= 0 && std::size_t(m_.defaultScene) < m_.scenes.size() ? m_.defaultScene : 0;
    roots = m_.scenes[s].nodes;
  } else {
    // No scene: every node that is nobody's child is a root.
    std::vector<char> is_child(m_.nodes.size(), 0);
    for (const auto& n : m_.nodes)
      for (int c : n.children)
        if (c >= 0 && std::size_t(c) < m_.nodes.size()) is_child[c] = 1;
    for (std::size_t i = 0; i < m_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(int(i));
  }
  visited_.assign(m_.nodes.size(), 0);
  for (int root : roots) {
    if (auto r = visit(root); !r) return r;
  }
  return {};
}

// Walks the hierarchy without recursion, so a deep or cyclic node graph cannot overflow the stack.
Result<void> Builder::visit(int root) {
  struct Item {
    int node;
    glm::dmat4 parent;
    NodeSettings settings;
  };
  std::vector<Item> stack{{root, glm::dmat4(1.0), NodeSettings{}}};
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    if (item.node < 0 || std::size_t(item.node) >= m_.nodes.size()) {
      return bad_input(file_, "the scene refers to node " + std::to_string(item.node) + ", which does not exist");
    }
    if (visited_[item.node]) {
      return bad_input(file_, "node " + std::to_string(item.node) +
                                  " is reached twice: the node hierarchy has a cycle or a node with two parents");
    }
    visited_[item.node] = 1;
    const auto& node = m_.nodes[item.node];
    glm::dmat4 world = item.parent * node_matrix(node);
    if (!finite(world)) {
      return bad_input(file_, "node " + std::to_string(item.node) + " has a transform that is not finite");
    }
    NodeSettings settings = item.settings;
    if (node.extras.IsObject() && node.extras.Has("kiln")) {
      const auto& k = node.extras.Get("kiln");
      if (k.IsObject() && k.Has("lightmap") && k.Get("lightmap").IsBool() && !k.Get("lightmap").Get<bool>()) {
        settings.lightmapped = false;
      }
      const bool probe = k.IsObject() && k.Has("probe") && k.Get("probe").IsBool() && k.Get("probe").Get<bool>();
      const bool reflection = k.IsObject() && k.Has("reflection_probe") && k.Get("reflection_probe").IsBool() &&
                              k.Get("reflection_probe").Get<bool>();
      if (probe || reflection) {
        const glm::dvec4 origin = world * glm::dvec4(0.0, 0.0, 0.0, 1.0);
        scene_.probe_nodes.push_back({node.name.empty() ? "node " + std::to_string(item.node) : node.name, item.node,
                                      glm::vec3(origin), reflection});
      }
      double s = number_or(k, "scale", 1.0);
      if (std::isfinite(s) && s > 0.0) {
        settings.scale *= s;
      } else {
        warn("invalid_value",
             "node " + std::to_string(item.node) + ": extras.kiln.scale must be a positive number; ignored");
      }
    }
    if (auto r = add_node(item.node, world, settings); !r) return r;
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) {
      stack.push_back({*it, world, settings});
    }
  }
  return {};
}

Result<void> Builder::add_node(int index, const glm::dmat4& world, const NodeSettings& settings) {
  const auto& node = m_.nodes[index];
  if (node.mesh >= 0) {
    if (std::size_t(node.mesh) >= m_.meshes.size()) {
      return bad_input(file_, "node " + std::to_string(index) + " refers to mesh " + std::to_string(node.mesh) +
                                  ", which does not exist");
    }
    const auto& mesh = m_.meshes[node.mesh];
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      if (auto r = add_primitive(index, node.mesh, int(p), world, settings); !r) return r;
    }
  }
  if (node.camera >= 0) add_camera(index, world);
  return add_light(index, world);
}

void Builder::add_camera(int index, const glm::dmat4& world) {
  const auto& node = m_.nodes[index];
  if (std::size_t(node.camera) >= m_.cameras.size()) {
    warn("invalid_value", "node " + std::to_string(index) + " refers to camera " + std::to_string(node.camera) +
                              ", which does not exist; ignored");
    return;
  }
  const auto& gc = m_.cameras[std::size_t(node.camera)];
  if (gc.type != "perspective") return;
  Camera cam;
  cam.name = gc.name.empty() ? node.name : gc.name;
  cam.node = index;
  cam.position = glm::vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
  const glm::dvec3 f = glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0);
  const glm::dvec3 u = glm::dmat3(world) * glm::dvec3(0.0, 1.0, 0.0);
  const glm::dvec3 side = glm::cross(f, u);
  const double yfov = gc.perspective.yfov;
  if (!(glm::length(f) > 0.0) || !(glm::length(side) > 0.0) || !(yfov > 0.0 && yfov < M_PI)) {
    warn("invalid_value", "camera " + std::to_string(node.camera) + " on node " + std::to_string(index) +
                              " has a degenerate transform or field of view; ignored");
    return;
  }
  cam.forward = glm::vec3(glm::normalize(f));
  cam.up = glm::vec3(glm::normalize(glm::cross(side, f)));
  cam.yfov = float(yfov);
  if (gc.perspective.znear > 0.0) cam.znear = float(gc.perspective.znear);
  scene_.cameras.push_back(cam);
}

Result<void> Builder::add_light(int index, const glm::dmat4& world) {
  const auto& node = m_.nodes[index];
  auto ext = node.extensions.find("KHR_lights_punctual");
  if (ext == node.extensions.end()) return {};
  double li = number_or(ext->second, "light", -1.0);
  if (li < 0.0 || li >= double(m_.lights.size())) {
    warn("invalid_light", "node " + std::to_string(index) + " refers to light " + std::to_string(int(li)) +
                              ", which does not exist; ignored");
    return {};
  }
  const auto& gl = m_.lights[std::size_t(li)];
  Light light;
  light.name = gl.name.empty() ? node.name : gl.name;
  light.node = index;
  if (gl.type == "point") {
    light.type = LightType::point;
  } else if (gl.type == "spot") {
    light.type = LightType::spot;
  } else if (gl.type == "directional") {
    light.type = LightType::directional;
  } else {
    warn("invalid_light", "light " + std::to_string(int(li)) + " has unknown type '" + gl.type + "'; ignored");
    return {};
  }
  if (gl.color.size() == 3) light.color = glm::vec3(float(gl.color[0]), float(gl.color[1]), float(gl.color[2]));
  light.intensity = float(gl.intensity);
  light.range = float(gl.range);
  light.inner_cone_angle = float(gl.spot.innerConeAngle);
  light.outer_cone_angle = float(gl.spot.outerConeAngle);
  if (gl.extras.IsObject() && gl.extras.Has("kiln")) {
    const auto& k = gl.extras.Get("kiln");
    if (k.IsObject() && k.Has("mixed") && k.Get("mixed").IsBool()) light.mixed = k.Get("mixed").Get<bool>();
  }
  bool ok = std::isfinite(light.intensity) && light.intensity >= 0.0f && std::isfinite(light.range) &&
            light.range >= 0.0f && glm::all(glm::greaterThanEqual(light.color, glm::vec3(0.0f))) &&
            std::isfinite(light.color.x + light.color.y + light.color.z);
  if (!ok) {
    warn("invalid_light",
         "light " + std::to_string(int(li)) + " has a negative or non-finite colour, intensity or range; ignored");
    return {};
  }
  if (light.type == LightType::spot &&
      !(light.inner_cone_angle >= 0.0f && light.inner_cone_angle < light.outer_cone_angle &&
        light.outer_cone_angle <= 1.5707964f)) {
    warn("invalid_light",
         "light " + std::to_string(int(li)) + ": spot cone angles must satisfy 0 <= inner < outer <= pi/2; clamped");
    light.outer_cone_angle = std::clamp(light.outer_cone_angle, 1e-4f, 1.5707964f);
    light.inner_cone_angle = std::clamp(light.inner_cone_angle, 0.0f, light.outer_cone_angle * 0.999f);
  }
  light.position = glm::vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
  glm::dvec3 dir = glm::dmat3(world) * glm::dvec3(0.0, 0.0, -1.0);
  double len = glm::length(dir);
  light.direction = len > 0.0 ? glm::vec3(dir / len) : glm::vec3(0.0f, 0.0f, -1.0f);
  scene_.lights.push_back(std::move(light));
  return {};
}

Result<void> Builder::add_primitive(int node_index, int mesh_index, int p, const glm::dmat4& world,
                                    const NodeSettings& settings) {
  const auto& node = m_.nodes[node_index];
  const auto& prim = m_.meshes[mesh_index].primitives[p];
  std::string role_suffix = " of mesh " + std::to_string(mesh_index) + ", primitive " + std::to_string(p);
  std::string where = "mesh " + std::to_string(mesh_index) + ", primitive " + std::to_string(p);

  int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    warn("skipped_primitive", where + " draws points or lines (mode " + std::to_string(mode) + "); skipped");
    return {};
  }
  auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) {
    warn("skipped_primitive", where + " has no POSITION attribute; skipped");
    return {};
  }
  auto positions = Accessor::open(m_, pos_it->second, file_, "POSITION" + role_suffix);
  if (!positions) return positions.error();
  if (positions->type() != TINYGLTF_TYPE_VEC3) {
    return bad_input(file_, "accessor " + std::to_string(pos_it->second) + " (POSITION" + role_suffix + ") has type " +
                                std::string(type_name(positions->type())) + ", expected VEC3");
  }
  const std::size_t n = positions->count();

  auto open_optional = [&](const char* semantic, int expected_type) -> Result<std::optional<Accessor>> {
    auto it = prim.attributes.find(semantic);
    if (it == prim.attributes.end()) return std::optional<Accessor>{};
    auto acc = Accessor::open(m_, it->second, file_, std::string(semantic) + role_suffix);
    if (!acc) return acc.error();
    if (acc->type() != expected_type) {
      return bad_input(file_, "accessor " + std::to_string(it->second) + " (" + semantic + role_suffix + ") has type " +
                                  std::string(type_name(acc->type())) + ", expected " +
                                  std::string(type_name(expected_type)));
    }
    if (acc->count() != n) {
      return bad_input(file_, "accessor " + std::to_string(it->second) + " (" + semantic + role_suffix + ") has " +
                                  std::to_string(acc->count()) + " elements but POSITION has " + std::to_string(n));
    }
    return std::optional<Accessor>(std::move(*acc));
  };
  auto normals = open_optional("NORMAL", TINYGLTF_TYPE_VEC3);
  if (!normals) return normals.error();
  auto uvs = open_optional("TEXCOORD_0", TINYGLTF_TYPE_VEC2);
  if (!uvs) return uvs.error();
  auto uvs1 = open_optional("TEXCOORD_1", TINYGLTF_TYPE_VEC2);
  if (!uvs1) return uvs1.error();

  // Element indices, in drawing order.
  std::vector<std::uint32_t> order;
  if (prim.indices >= 0) {
    auto idx = Accessor::open(m_, prim.indices, file_, "indices" + role_suffix);
    if (!idx) return idx.error();
    int ct = idx->component_type();
    if (idx->type() != TINYGLTF_TYPE_SCALAR ||
        (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
         ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
      return bad_input(file_, "accessor " + std::to_string(prim.indices) + " (indices" + role_suffix +
                                  ") must be a SCALAR of unsigned integers");
    }
    order.resize(idx->count());
    for (std::size_t i = 0; i < order.size(); ++i) {
      order[i] = idx->get_uint(i);
      if (order[i] >= n) {
        return bad_input(file_, "index " + std::to_string(order[i]) + " at position " + std::to_string(i) +
                                    " of accessor " + std::to_string(prim.indices) + " (indices" + role_suffix +
                                    ") is out of range: the primitive has " + std::to_string(n) + " vertices");
      }
    }
  } else {
    if (n > std::numeric_limits<std::uint32_t>::max()) {
      return bad_input(file_, where + " has too many vertices");
    }
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = std::uint32_t(i);
  }

  Instance inst;
  inst.node = node_index;
  inst.mesh = mesh_index;
  inst.primitive = p;
  inst.name = (node.name.empty() ? "node " + std::to_string(node_index) : node.name) + "/" + std::to_string(p);
  inst.local_to_world = world;
  inst.lightmapped = settings.lightmapped;
  inst.lightmap_scale = float(settings.scale);
  inst.mirrored = glm::determinant(glm::dmat3(world)) < 0.0;

  // Strips and fans become lists (glTF 2.0 §3.7.2.1); their degenerate joining triangles are dropped.
  auto push = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, bool drop_degenerate) {
    if (drop_degenerate && (a == b || b == c || a == c)) return;
    if (inst.mirrored) std::swap(b, c);  // a negative determinant flips the front face (glTF 2.0 §3.7.4)
    inst.indices.insert(inst.indices.end(), {a, b, c});
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (order.size() % 3 != 0) {
      warn("invalid_value", where + ": " + std::to_string(order.size()) +
                                " indices is not a multiple of 3; the last incomplete triangle is ignored");
    }
    for (std::size_t i = 0; i + 2 < order.size(); i += 3) push(order[i], order[i + 1], order[i + 2], false);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < order.size(); ++i) {
      if (i % 2 == 0) {
        push(order[i], order[i + 1], order[i + 2], true);
      } else {
        push(order[i], order[i + 2], order[i + 1], true);
      }
    }
  } else {
    for (std::size_t i = 0; i + 2 < order.size(); ++i) push(order[i + 1], order[i + 2], order[0], true);
  }

  inst.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    glm::dvec3 local(positions->get_float(i, 0), positions->get_float(i, 1), positions->get_float(i, 2));
    if (!std::isfinite(local.x) || !std::isfinite(local.y) || !std::isfinite(local.z)) {
      return bad_input(file_, "vertex " + std::to_string(i) + " of accessor " + std::to_string(pos_it->second) +
                                  " (POSITION" + role_suffix +
                                  ") is not finite: " + format_vec3(local.x, local.y, local.z));
    }
    glm::dvec3 w = glm::dvec3(world * glm::dvec4(local, 1.0));
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) || std::abs(w.x) > 3e38 ||
        std::abs(w.y) > 3e38 || std::abs(w.z) > 3e38) {
      return bad_input(file_, "vertex " + std::to_string(i) + " of " + where + " is not finite in world space");
    }
    inst.positions[i] = glm::vec3(w);
  }

  if (*normals) {
    const Accessor& na = **normals;
    glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(world)));
    inst.normals.resize(n);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < n; ++i) {
      glm::dvec3 v = normal_matrix * glm::dvec3(na.get_float(i, 0), na.get_float(i, 1), na.get_float(i, 2));
      double len = glm::length(v);
      if (!(len > 0.0) || !std::isfinite(len)) {
        ++bad;
      } else {
        inst.normals[i] = glm::vec3(v / len);
      }
    }
    if (bad > 0) {
      warn("invalid_normals", where + ": " + std::to_string(bad) + " of " + std::to_string(n) +
                                  " normals are zero or not finite; the primitive's normals are ignored");
      inst.normals.clear();
    }
  }
  auto read_uvs = [&](const std::optional<Accessor>& acc, const char* semantic, std::vector<glm::vec2>& out) {
    if (!acc) return;
    out.resize(n);
    bool ok = true;
    for (std::size_t i = 0; i < n && ok; ++i) {
      out[i] = glm::vec2(acc->get_float(i, 0), acc->get_float(i, 1));
      ok = std::isfinite(out[i].x) && std::isfinite(out[i].y);
    }
    if (!ok) {
      warn("invalid_value", where + ": " + semantic + " holds non-finite values; ignored");
      out.clear();
    }
  };
  read_uvs(*uvs, "TEXCOORD_0", inst.uv0);
  read_uvs(*uvs1, "TEXCOORD_1", inst.uv1);
  if (prim.extras.IsObject() && prim.extras.Has("kiln")) {
    const double page = number_or(prim.extras.Get("kiln"), "page", -1.0);
    if (page >= 0.0 && page < 65536.0 && page == std::floor(page)) inst.lightmap_page = int(page);
  }

  if (prim.material >= 0) {
    if (std::size_t(prim.material) >= m_.materials.size()) {
      return bad_input(file_,
                       where + " refers to material " + std::to_string(prim.material) + ", which does not exist");
    }
    inst.material = prim.material;
  } else {
    inst.material = default_material();
  }
  scene_.instances.push_back(std::move(inst));
  return {};
}

}  // namespace

namespace {

// Decodes what baking reads: base colour and emissive images, both sRGB-encoded (glTF 2.0 §3.9); and for
// the runtime (options.decode_normal_maps) normal maps, linear (2: an image only a normal map reads).
Result<void> decode_images(Scene& scene, const GltfSource& source, const LoadOptions& options,
                           const std::string& file) {
  std::vector<char> needed(scene.images.size(), 0);
  if (options.decode_normal_maps)
    for (const auto& mat : scene.materials)
      if (mat.normal_texture.valid()) needed[mat.normal_texture.image] = 2;
  for (const auto& mat : scene.materials) {
    if (mat.base_color_texture.valid()) needed[mat.base_color_texture.image] = 1;
    if (mat.emissive_texture.valid()) needed[mat.emissive_texture.image] = 1;
  }
  std::size_t total = scene.images.size() - std::size_t(std::count(needed.begin(), needed.end(), 0)), done = 0;
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    if (!needed[i]) continue;
    if (!report(options.progress, "load", double(done) / double(total))) {
      return Error{ErrorCode::cancelled, file + ": loading cancelled"};
    }
    const auto& encoded = source.model.images[i].image;
    if (!encoded.empty()) {
      auto decoded = decode_image(encoded.data(), encoded.size(), needed[i] == 1, file,
                                  "image " + std::to_string(i) + " '" + scene.images[i].source + "'");
      if (!decoded) return decoded.error();
      decoded->name = scene.images[i].name;
      decoded->source = scene.images[i].source;
      scene.images[i] = std::move(*decoded);
    }
    ++done;
  }
  if (total > 0) report(options.progress, "load", 1.0);
  return {};
}

}  // namespace

Result<Scene> load_gltf(const fs::path& path, const std::vector<unsigned char>& bytes, bool binary,
                        const LoadOptions& options) {
  const std::string file = path.string();
  auto source = std::make_shared<GltfSource>();
  source->base_dir = path.parent_path();

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded_image, nullptr);
  std::vector<fs::path> files_read;
  loader.SetFsCallbacks({fs_file_exists, fs_expand, fs_read, fs_write, &files_read});
  std::string err, warnings;
  std::string base_dir = source->base_dir.empty() ? "." : source->base_dir.string();
  bool ok = false;
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&source->model, &err, &warnings, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), base_dir);
    } else {
      ok = loader.LoadASCIIFromString(&source->model, &err, &warnings, reinterpret_cast<const char*>(bytes.data()),
                                      static_cast<unsigned int>(bytes.size()), base_dir);
    }
  } catch (const std::exception& e) {
    return bad_input(file, std::string("cannot parse: ") + e.what());
  }
  if (!ok) {
    std::string why = describe_tinygltf_error(err.empty() ? warnings : err);
    if (binary) why = "invalid or truncated GLB container: " + why;
    return bad_input(file, why);
  }

  for (const auto& ext : source->model.extensionsRequired) {
    if (!kSupportedRequired.count(ext)) {
      return bad_input(file, "requires the extension " + ext + ", which kiln does not support");
    }
  }
  // Every buffer view must lie inside its buffer, even those kiln itself does not read, since saving
  // copies them.
  for (std::size_t v = 0; v < source->model.bufferViews.size(); ++v) {
    const auto& view = source->model.bufferViews[v];
    if (view.buffer < 0 || std::size_t(view.buffer) >= source->model.buffers.size() ||
        std::uint64_t(view.byteOffset) + view.byteLength > source->model.buffers[view.buffer].data.size()) {
      return bad_input(
          file, "buffer view " + std::to_string(v) + " runs past the end of buffer " + std::to_string(view.buffer));
    }
  }

  Scene scene;
  scene.path = path;
  scene.format = binary ? SourceFormat::glb : SourceFormat::gltf;
  scene.files.push_back(path);
  for (const auto& f : files_read)
    if (std::find(scene.files.begin(), scene.files.end(), f) == scene.files.end()) scene.files.push_back(f);
  Builder builder(source->model, file, scene);
  if (auto r = builder.build(); !r) return r.error();

  if (options.decode_images)
    if (auto r = decode_images(scene, *source, options, file); !r) return r.error();
  // A texture whose image could not be read is dropped from the material (the warning says so).
  for (auto& mat : scene.materials) {
    for (TextureRef* ref : {&mat.base_color_texture, &mat.emissive_texture, &mat.normal_texture}) {
      if (ref->valid() && source->model.images[ref->image].image.empty()) *ref = TextureRef{};
    }
  }
  if (scene.instances.empty()) {
    return bad_input(file, "contains no triangles (no mesh primitive with triangles in the scene)");
  }
  scene.gltf = std::move(source);
  return scene;
}

}  // namespace kiln::scene::detail
