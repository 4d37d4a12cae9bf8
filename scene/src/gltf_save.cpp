// .glb writer. The source document is copied, the updated primitives are rewritten over their new
// vertices, all buffers are merged into the GLB's one binary chunk (external images embedded as buffer
// views), and tinygltf serializes the rest unchanged. OBJ scenes first become a glTF document here.
#include "kiln/scene/save.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "accessor.h"
#include "gltf_source.h"

namespace kiln::scene {

namespace fs = std::filesystem;
using detail::Accessor;

namespace {

// Where an instance lives in the document being written.
struct Slot {
  int node = -1, mesh = -1, primitive = -1;
};

void align(std::vector<unsigned char>& data, std::size_t alignment) {
  data.resize((data.size() + alignment - 1) / alignment * alignment, 0);
}

// Appends bytes to the staging buffer as a new buffer view; returns its index.
int add_view(tinygltf::Model& model, int buffer, std::vector<unsigned char>& staging, const void* bytes,
             std::size_t size, int target) {
  align(staging, 4);
  tinygltf::BufferView view;
  view.buffer = buffer;
  view.byteOffset = staging.size();
  view.byteLength = size;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  staging.insert(staging.end(), p, p + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

int add_float_accessor(tinygltf::Model& model, int buffer, std::vector<unsigned char>& staging, const float* data,
                       std::size_t count, int components, bool with_bounds) {
  tinygltf::Accessor acc;
  acc.bufferView =
      add_view(model, buffer, staging, data, count * components * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  acc.type = components == 2 ? TINYGLTF_TYPE_VEC2 : components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
  acc.count = count;
  if (with_bounds && count > 0) {
    acc.minValues.assign(components, std::numeric_limits<double>::infinity());
    acc.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < count; ++i)
      for (int c = 0; c < components; ++c) {
        acc.minValues[c] = std::min(acc.minValues[c], double(data[i * components + c]));
        acc.maxValues[c] = std::max(acc.maxValues[c], double(data[i * components + c]));
      }
  }
  model.accessors.push_back(acc);
  return int(model.accessors.size() - 1);
}

int add_index_accessor(tinygltf::Model& model, int buffer, std::vector<unsigned char>& staging,
                       const std::vector<std::uint32_t>& indices, std::size_t vertex_count) {
  tinygltf::Accessor acc;
  acc.type = TINYGLTF_TYPE_SCALAR;
  acc.count = indices.size();
  if (vertex_count <= 65535) {
    std::vector<std::uint16_t> small(indices.begin(), indices.end());
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    acc.bufferView =
        add_view(model, buffer, staging, small.data(), small.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  } else {
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.bufferView =
        add_view(model, buffer, staging, indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  model.accessors.push_back(acc);
  return int(model.accessors.size() - 1);
}

// Copies accessor `index` through vertex_ref into a new, tightly packed accessor of the same type.
Result<int> remap_accessor(tinygltf::Model& model, int index, const std::vector<std::uint32_t>& vertex_ref, int buffer,
                           std::vector<unsigned char>& staging, const std::string& file, const std::string& role,
                           bool bounds) {
  auto src = Accessor::open(model, index, file, role);
  if (!src) return src.error();
  std::vector<unsigned char> packed(vertex_ref.size() * src->element_size());
  for (std::size_t i = 0; i < vertex_ref.size(); ++i) {
    if (vertex_ref[i] >= src->count()) {
      return Error{ErrorCode::internal,
                   file + ": " + role + ": vertex_ref " + std::to_string(vertex_ref[i]) + " is out of range"};
    }
    std::memcpy(packed.data() + i * src->element_size(), src->element(vertex_ref[i]), src->element_size());
  }
  const tinygltf::Accessor& original = model.accessors[index];
  tinygltf::Accessor acc;
  acc.name = original.name;
  acc.componentType = original.componentType;
  acc.type = original.type;
  acc.normalized = original.normalized;
  acc.count = vertex_ref.size();
  acc.extras = original.extras;
  acc.extensions = original.extensions;
  acc.bufferView = add_view(model, buffer, staging, packed.data(), packed.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  if (bounds && !vertex_ref.empty()) {  // POSITION must carry min and max (glTF 2.0 §3.7.2.1)
    int n = src->components();
    acc.minValues.assign(n, std::numeric_limits<double>::infinity());
    acc.maxValues.assign(n, -std::numeric_limits<double>::infinity());
    for (std::uint32_t v : vertex_ref)
      for (int c = 0; c < n; ++c) {
        double x = src->get_float(v, c);
        acc.minValues[c] = std::min(acc.minValues[c], x);
        acc.maxValues[c] = std::max(acc.maxValues[c], x);
      }
  }
  model.accessors.push_back(acc);
  return int(model.accessors.size() - 1);
}

tinygltf::Value with_kiln_member(const tinygltf::Value& extras, const std::string& key, tinygltf::Value value) {
  tinygltf::Value::Object root = extras.IsObject() ? extras.Get<tinygltf::Value::Object>() : tinygltf::Value::Object{};
  tinygltf::Value::Object kiln;
  if (auto it = root.find("kiln"); it != root.end() && it->second.IsObject()) {
    kiln = it->second.Get<tinygltf::Value::Object>();
  }
  kiln[key] = std::move(value);
  root["kiln"] = tinygltf::Value(std::move(kiln));
  return tinygltf::Value(std::move(root));
}

std::string mime_for(const std::vector<unsigned char>& bytes, const std::string& uri) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG", 4) == 0) return "image/png";
  if (bytes.size() >= 3 && std::memcmp(bytes.data(), "\xff\xd8\xff", 3) == 0) return "image/jpeg";
  std::string ext = fs::path(uri).extension().string();
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "application/octet-stream";
}

// A new glTF document for a scene that has none (OBJ): one node and mesh per instance, in world space.
tinygltf::Model model_from_scene(const Scene& scene, std::vector<Slot>& slots, const std::string& generator) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = generator;
  model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;
  bool emissive_strength = false;
  for (const auto& mat : scene.materials) {
    tinygltf::Material gm;
    gm.name = mat.name;
    gm.pbrMetallicRoughness.baseColorFactor = {mat.base_color.r, mat.base_color.g, mat.base_color.b, mat.base_color.a};
    gm.pbrMetallicRoughness.metallicFactor = mat.metallic;
    gm.pbrMetallicRoughness.roughnessFactor = mat.roughness;
    float peak = std::max({mat.emissive.r, mat.emissive.g, mat.emissive.b});
    if (peak > 0.0f) {
      float scale = peak > 1.0f ? peak : 1.0f;  // factors stay in [0, 1]; the rest goes to emissive_strength
      gm.emissiveFactor = {mat.emissive.r / scale, mat.emissive.g / scale, mat.emissive.b / scale};
      if (scale > 1.0f) {
        tinygltf::Value::Object ext{{"emissiveStrength", tinygltf::Value(double(scale))}};
        gm.extensions["KHR_materials_emissive_strength"] = tinygltf::Value(std::move(ext));
        emissive_strength = true;
      }
    }
    gm.alphaMode = std::string(to_string(mat.alpha_mode));
    gm.alphaCutoff = mat.alpha_cutoff;
    gm.doubleSided = mat.double_sided;
    if (mat.base_color_texture.valid()) {
      const Image& img = scene.images[mat.base_color_texture.image];
      std::ifstream in(scene.path.parent_path() / img.source, std::ios::binary);
      std::vector<unsigned char> bytes(std::istreambuf_iterator<char>(in), {});
      if (!bytes.empty()) {
        tinygltf::Image gi;
        gi.name = img.source;
        gi.mimeType = mime_for(bytes, img.source);
        gi.bufferView = add_view(model, 0, data, bytes.data(), bytes.size(), 0);
        model.images.push_back(gi);
        tinygltf::Texture tex;
        tex.source = int(model.images.size() - 1);
        model.textures.push_back(tex);
        gm.pbrMetallicRoughness.baseColorTexture.index = int(model.textures.size() - 1);
      }
    }
    model.materials.push_back(gm);
  }
  if (emissive_strength) model.extensionsUsed.push_back("KHR_materials_emissive_strength");
  tinygltf::Scene root;
  for (const auto& inst : scene.instances) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = inst.material;
    prim.attributes["POSITION"] =
        add_float_accessor(model, 0, data, &inst.positions[0].x, inst.positions.size(), 3, true);
    if (!inst.normals.empty()) {
      prim.attributes["NORMAL"] = add_float_accessor(model, 0, data, &inst.normals[0].x, inst.normals.size(), 3, false);
    }
    if (!inst.uv0.empty()) {
      prim.attributes["TEXCOORD_0"] = add_float_accessor(model, 0, data, &inst.uv0[0].x, inst.uv0.size(), 2, false);
    }
    prim.indices = add_index_accessor(model, 0, data, inst.indices, inst.positions.size());
    tinygltf::Mesh mesh;
    mesh.name = inst.name;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = inst.name;
    node.mesh = int(model.meshes.size() - 1);
    model.nodes.push_back(node);
    root.nodes.push_back(int(model.nodes.size() - 1));
    slots.push_back({int(model.nodes.size() - 1), node.mesh, 0});
  }
  model.scenes.push_back(root);
  model.defaultScene = 0;
  return model;
}

// Moves every buffer into buffer 0, the GLB binary chunk, fixing the buffer views that point into them.
void merge_buffers(tinygltf::Model& model) {
  if (model.buffers.size() <= 1 && (model.buffers.empty() || model.buffers[0].uri.empty())) return;
  std::vector<unsigned char> merged;
  std::vector<std::size_t> offset(model.buffers.size());
  for (std::size_t b = 0; b < model.buffers.size(); ++b) {
    align(merged, 16);
    offset[b] = merged.size();
    merged.insert(merged.end(), model.buffers[b].data.begin(), model.buffers[b].data.end());
  }
  for (auto& view : model.bufferViews) {
    view.byteOffset += offset[view.buffer];
    view.buffer = 0;
  }
  tinygltf::Buffer one = model.buffers[0];
  one.uri.clear();
  one.data = std::move(merged);
  model.buffers.assign(1, std::move(one));
}

bool keep_uri(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*, void*) {
  return false;  // never write image files: embedded images are buffer views, missing ones keep their URI
}

Result<void> write_atomically(const fs::path& output, const std::string& bytes) {
  const std::string file = output.string();
  std::error_code ec;
  if (output.has_parent_path()) fs::create_directories(output.parent_path(), ec);
  fs::path tmp = output;
  tmp += ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out || !out.write(bytes.data(), std::streamsize(bytes.size())) || !out.flush()) {
      fs::remove(tmp, ec);
      return Error{ErrorCode::io, file + ": cannot write the file"};
    }
  }
  fs::rename(tmp, output, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Error{ErrorCode::io, file + ": cannot write the file: " + ec.message()};
  }
  return {};
}

// extras.kiln.lightmap of a page's primitives; the page's embedded file goes into buffer 0 once.
tinygltf::Value lightmap_value(tinygltf::Model& model, const PageLightmap& lm, int page) {
  tinygltf::Value::Object files;
  for (const auto& [encoding, file] : lm.files) files[encoding] = tinygltf::Value(file);
  tinygltf::Value::Object v{{"page", tinygltf::Value(page)},
                            {"file", tinygltf::Value(lm.file)},
                            {"encoding", tinygltf::Value(lm.encoding)},
                            {"texCoord", tinygltf::Value(1)},
                            {"files", tinygltf::Value(std::move(files))}};
  if (lm.range > 0.0) v["range"] = tinygltf::Value(lm.range);
  if (!lm.shadowmask.empty()) v["shadowmask"] = tinygltf::Value(lm.shadowmask);
  if (lm.embedded.empty()) return tinygltf::Value(std::move(v));
  if (model.buffers.empty()) model.buffers.emplace_back();
  const int view = add_view(model, 0, model.buffers[0].data, lm.embedded.data(), lm.embedded.size(), 0);
  if (lm.embedded_mime_type == "image/png") {
    tinygltf::Image image;
    image.bufferView = view;
    image.mimeType = lm.embedded_mime_type;
    image.name = lm.file;
    model.images.push_back(image);
    tinygltf::Sampler sampler;  // bilinear, clamped: charts end at the page's padding
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = int(model.images.size() - 1);
    texture.sampler = int(model.samplers.size() - 1);
    texture.name = lm.file;
    model.textures.push_back(texture);
    v["texture"] = tinygltf::Value(int(model.textures.size() - 1));
  } else {
    v["bufferView"] = tinygltf::Value(view);
    v["mimeType"] = tinygltf::Value(lm.embedded_mime_type);
  }
  return tinygltf::Value(std::move(v));
}

}  // namespace

Result<void> save_glb(const Scene& scene, std::span<const InstanceUpdate> updates, const fs::path& output,
                      const SaveOptions& options) {
  const std::string file = output.string();
  std::vector<Slot> slots;
  tinygltf::Model model;
  if (scene.gltf) {
    model = scene.gltf->model;
    for (const auto& inst : scene.instances) slots.push_back({inst.node, inst.mesh, inst.primitive});
  } else {
    model = model_from_scene(scene, slots, options.generator);
  }
  const std::vector<tinygltf::Mesh> source_meshes = model.meshes;

  struct Lightmapped {
    int mesh, primitive, page;
  };
  std::vector<Lightmapped> lightmapped;  // the primitives rewritten, for their extras.kiln.lightmap

  // New data goes into a staging buffer appended after the source's buffers; merged below.
  const int staging_index = int(model.buffers.size());
  std::vector<unsigned char> staging;

  // A node whose mesh no other node uses is rewritten in place; otherwise it gets its own copy.
  std::vector<int> users(model.meshes.size(), 0);
  for (const auto& node : model.nodes)
    if (node.mesh >= 0 && std::size_t(node.mesh) < users.size()) ++users[node.mesh];
  std::map<int, int> target_mesh_of_node;

  for (const auto& u : updates) {
    if (u.instance >= scene.instances.size() || u.instance >= slots.size()) {
      return Error{ErrorCode::internal, file + ": update for instance " + std::to_string(u.instance) + " out of range"};
    }
    const Instance& inst = scene.instances[u.instance];
    const Slot slot = slots[u.instance];
    if (u.uv1.size() != u.vertex_ref.size() || u.indices.size() % 3 != 0) {
      return Error{ErrorCode::internal, file + ": update for instance '" + inst.name + "' is inconsistent"};
    }
    for (std::uint32_t i : u.indices) {
      if (i >= u.vertex_ref.size()) {
        return Error{ErrorCode::internal, file + ": update for instance '" + inst.name + "' has an index out of range"};
      }
    }
    auto [it, inserted] = target_mesh_of_node.try_emplace(slot.node, slot.mesh);
    if (inserted && users[slot.mesh] > 1) {
      model.meshes.push_back(source_meshes[slot.mesh]);
      it->second = int(model.meshes.size() - 1);
      model.nodes[slot.node].mesh = it->second;
    }
    tinygltf::Primitive& prim = model.meshes[it->second].primitives[slot.primitive];
    const tinygltf::Primitive src = source_meshes[slot.mesh].primitives[slot.primitive];
    std::string role = " of mesh " + std::to_string(slot.mesh) + ", primitive " + std::to_string(slot.primitive);

    prim.attributes.clear();
    for (const auto& [name, index] : src.attributes) {
      if (name == "TEXCOORD_1") continue;  // replaced by the lightmap UVs
      auto acc =
          remap_accessor(model, index, u.vertex_ref, staging_index, staging, file, name + role, name == "POSITION");
      if (!acc) return acc.error();
      prim.attributes[name] = *acc;
    }
    int uv1 = add_float_accessor(model, staging_index, staging, u.uv1.empty() ? nullptr : &u.uv1[0].x, u.uv1.size(), 2,
                                 false);
    prim.attributes["TEXCOORD_1"] = uv1;
    if (!src.attributes.count("TEXCOORD_0")) prim.attributes["TEXCOORD_0"] = uv1;  // glTF: no TEXCOORD_1 without _0
    prim.targets.clear();
    for (const auto& target : src.targets) {
      std::map<std::string, int> remapped;
      for (const auto& [name, index] : target) {
        auto acc = remap_accessor(model, index, u.vertex_ref, staging_index, staging, file,
                                  "morph target " + name + role, name == "POSITION");
        if (!acc) return acc.error();
        remapped[name] = *acc;
      }
      prim.targets.push_back(std::move(remapped));
    }
    std::vector<std::uint32_t> indices = u.indices;
    if (inst.mirrored) {  // undo the winding flip the loader applied for a negative determinant
      for (std::size_t t = 0; t + 2 < indices.size(); t += 3) std::swap(indices[t + 1], indices[t + 2]);
    }
    prim.indices = add_index_accessor(model, staging_index, staging, indices, u.vertex_ref.size());
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.extras = with_kiln_member(src.extras, "page", tinygltf::Value(u.page));
    lightmapped.push_back({it->second, int(slot.primitive), u.page});
  }

  if (!staging.empty()) {
    tinygltf::Buffer buffer;
    buffer.data = std::move(staging);
    model.buffers.push_back(std::move(buffer));
  }
  merge_buffers(model);
  if (model.buffers.empty() && !model.images.empty()) model.buffers.emplace_back();
  // Embed images that came from data URIs or files next to the source, so the .glb stands alone.
  for (auto& image : model.images) {
    if (image.bufferView < 0 && !image.image.empty()) {
      image.mimeType = image.mimeType.empty() ? mime_for(image.image, image.uri) : image.mimeType;
      image.bufferView = add_view(model, 0, model.buffers[0].data, image.image.data(), image.image.size(), 0);
      image.uri.clear();
    }
    image.image.clear();
    image.as_is = false;
  }
  std::vector<tinygltf::Value> lightmaps;
  for (std::size_t p = 0; p < options.lightmaps.size(); ++p)
    lightmaps.push_back(lightmap_value(model, options.lightmaps[p], int(p)));
  for (const auto& [mesh, primitive, page] : lightmapped)
    if (page >= 0 && std::size_t(page) < lightmaps.size()) {
      tinygltf::Primitive& prim = model.meshes[std::size_t(mesh)].primitives[std::size_t(primitive)];
      prim.extras = with_kiln_member(prim.extras, "lightmap", lightmaps[std::size_t(page)]);
    }

  if (options.atlas) {
    const AtlasInfo& a = *options.atlas;
    tinygltf::Value::Object atlas{{"width", tinygltf::Value(a.width)},
                                  {"height", tinygltf::Value(a.height)},
                                  {"pages", tinygltf::Value(a.pages)},
                                  {"texel_density", tinygltf::Value(a.texel_density)},
                                  {"padding", tinygltf::Value(a.padding)}};
    model.extras = with_kiln_member(model.extras, "atlas", tinygltf::Value(std::move(atlas)));
  }

  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(keep_uri, nullptr);
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true)) {
    return Error{ErrorCode::internal, file + ": tinygltf failed to serialize the document"};
  }
  return write_atomically(output, out.str());
}

}  // namespace kiln::scene
