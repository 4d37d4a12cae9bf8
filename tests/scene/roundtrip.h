// check_round_trip(): load a scene, save it with lightmap UVs on every instance (and one split vertex per
// instance, as chart seams make), reload it, and check that the new data is there and everything else is
// as it was — compared with tinygltf's own parse of both files, independently of kiln's loader.
#pragma once

#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include <map>
#include "kiln/scene/load.h"
#include "kiln/scene/save.h"

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace kiln::scene::test_roundtrip {

inline bool keep_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                       const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  return true;
}

inline tinygltf::Model parse_with_tinygltf(const std::filesystem::path& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_bytes, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  std::string ext = path.extension().string();
  std::string head = test::read_text(path).substr(0, 4);
  bool ok = head == "glTF" ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << path << ": " << err;
  return model;
}

// The bytes of every element of a non-sparse accessor, packed.
inline std::vector<unsigned char> accessor_bytes(const tinygltf::Model& m, int index) {
  const auto& acc = m.accessors[index];
  std::vector<unsigned char> out;
  if (acc.bufferView < 0) return out;
  const auto& view = m.bufferViews[acc.bufferView];
  const int elem = tinygltf::GetComponentSizeInBytes(acc.componentType) * tinygltf::GetNumComponentsInType(acc.type);
  const std::size_t stride = view.byteStride ? view.byteStride : elem;
  const unsigned char* base = m.buffers[view.buffer].data.data() + view.byteOffset + acc.byteOffset;
  for (std::size_t i = 0; i < acc.count; ++i) out.insert(out.end(), base + i * stride, base + i * stride + elem);
  return out;
}

inline std::vector<unsigned char> image_bytes(const tinygltf::Model& m, const tinygltf::Image& img) {
  if (img.bufferView >= 0) {
    const auto& view = m.bufferViews[img.bufferView];
    const auto* p = m.buffers[view.buffer].data.data() + view.byteOffset;
    return {p, p + view.byteLength};
  }
  return img.image;
}

inline tinygltf::Value without_kiln(const tinygltf::Value& v) {
  if (!v.IsObject()) return v;
  auto obj = v.Get<tinygltf::Value::Object>();
  obj.erase("kiln");
  return obj.empty() ? tinygltf::Value() : tinygltf::Value(obj);
}

inline void check_round_trip(const std::filesystem::path& input) {
  SCOPED_TRACE(input.string());
  auto loaded = load_scene(input);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Scene& scene = *loaded;

  std::vector<InstanceUpdate> updates;
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    InstanceUpdate u;
    u.instance = i;
    u.page = int(i % 3);
    const std::uint32_t n = std::uint32_t(inst.positions.size());
    for (std::uint32_t v = 0; v < n; ++v) u.vertex_ref.push_back(v);
    u.indices = inst.indices;
    u.vertex_ref.push_back(u.indices[0]);  // split the first corner off, as a chart seam would
    u.indices[0] = n;
    for (std::size_t k = 0; k < u.vertex_ref.size(); ++k) {
      glm::vec3 p = inst.positions[u.vertex_ref[k]];
      u.uv1.emplace_back(std::fmod(std::abs(p.x) * 0.37f + 0.001f * float(k % 7), 1.0f),
                         std::fmod(std::abs(p.z) * 0.53f, 1.0f));
    }
    updates.push_back(std::move(u));
  }
  test::TempDir dir;
  const auto out = dir.path() / "sub" / "scene.glb";
  SaveOptions options;
  options.atlas = AtlasInfo{1024, 512, 3, 40.0, 2};
  auto saved = save_glb(scene, updates, out, options);
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  ASSERT_TRUE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename(), "scene.glb") << "left a temporary file behind";
  }

  // 1. kiln reads back the same world-space geometry over the new vertices.
  auto reloaded = load_scene(out);
  ASSERT_TRUE(reloaded.ok()) << reloaded.error().message;
  ASSERT_EQ(reloaded->instances.size(), scene.instances.size());
  const double size = std::max(1.0, glm::length(scene.bounds().size()));
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& a = scene.instances[i];
    const Instance& b = reloaded->instances[i];
    const InstanceUpdate& u = updates[i];
    ASSERT_EQ(b.positions.size(), u.vertex_ref.size()) << a.name;
    EXPECT_EQ(b.indices, u.indices) << a.name;
    for (std::size_t k = 0; k < u.vertex_ref.size(); ++k) {
      glm::vec3 pa = a.positions[u.vertex_ref[k]], pb = b.positions[k];
      ASSERT_NEAR(glm::length(glm::dvec3(pa - pb)), 0.0, 1e-5 * size) << a.name << " vertex " << k;
    }
    EXPECT_EQ(b.normals.empty(), a.normals.empty());
    if (a.uv0.empty()) {
      ASSERT_EQ(b.uv0.size(), u.uv1.size()) << "TEXCOORD_0 must carry the lightmap UVs where the input had none";
      for (std::size_t k = 0; k < u.uv1.size(); ++k) EXPECT_EQ(b.uv0[k], u.uv1[k]);
    } else {
      for (std::size_t k = 0; k < u.vertex_ref.size(); ++k) EXPECT_EQ(b.uv0[k], a.uv0[u.vertex_ref[k]]);
    }
    EXPECT_EQ(b.material < int(reloaded->materials.size()), true);
    EXPECT_EQ(reloaded->materials[b.material].name, scene.materials[a.material].name);
  }
  if (!scene.gltf) return;  // an OBJ has no document to preserve

  // 2. tinygltf's view: everything kiln did not touch is unchanged.
  const tinygltf::Model src = parse_with_tinygltf(input);
  const tinygltf::Model dst = parse_with_tinygltf(out);
  EXPECT_TRUE(src.asset == dst.asset);
  EXPECT_TRUE(src.scenes == dst.scenes);
  EXPECT_EQ(src.defaultScene, dst.defaultScene);
  // tinygltf's legacy `values` maps list the members present in the JSON; the writer leaves out members
  // equal to glTF's defaults, which changes those maps but not the materials.
  auto materials = [](std::vector<tinygltf::Material> ms) {
    for (auto& m : ms) m.values.clear(), m.additionalValues.clear();
    return ms;
  };
  EXPECT_TRUE(materials(src.materials) == materials(dst.materials));
  EXPECT_TRUE(src.textures == dst.textures);
  EXPECT_TRUE(src.samplers == dst.samplers);
  EXPECT_TRUE(src.animations == dst.animations);
  EXPECT_TRUE(src.skins == dst.skins);
  EXPECT_TRUE(src.cameras == dst.cameras);
  EXPECT_TRUE(src.lights == dst.lights);
  EXPECT_EQ(src.extensionsUsed, dst.extensionsUsed);
  EXPECT_EQ(src.extensionsRequired, dst.extensionsRequired);
  EXPECT_TRUE(src.extensions == dst.extensions);
  EXPECT_TRUE(without_kiln(src.extras) == without_kiln(dst.extras));
  ASSERT_EQ(dst.buffers.size(), src.buffers.empty() ? 0u : 1u);
  if (!dst.buffers.empty()) {
    EXPECT_TRUE(dst.buffers[0].uri.empty()) << "the .glb must carry its own data";
  }

  ASSERT_EQ(src.nodes.size(), dst.nodes.size());
  for (std::size_t n = 0; n < src.nodes.size(); ++n) {
    tinygltf::Node a = src.nodes[n], b = dst.nodes[n];
    EXPECT_TRUE(a.mesh < 0 ? b.mesh < 0 : b.mesh >= 0);
    a.mesh = b.mesh = -1;
    EXPECT_TRUE(a == b) << "node " << n;
  }
  ASSERT_EQ(src.images.size(), dst.images.size());
  for (std::size_t i = 0; i < src.images.size(); ++i) {
    EXPECT_EQ(src.images[i].name, dst.images[i].name);
    auto a = image_bytes(src, src.images[i]);
    if (a.empty()) {
      EXPECT_EQ(dst.images[i].uri, src.images[i].uri) << "a missing image keeps its URI";
    } else {
      EXPECT_EQ(a, image_bytes(dst, dst.images[i])) << "image " << i;
    }
  }
  ASSERT_GE(dst.accessors.size(), src.accessors.size());
  for (std::size_t i = 0; i < src.accessors.size(); ++i) {
    const auto &a = src.accessors[i], &b = dst.accessors[i];
    EXPECT_EQ(a.count, b.count);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.componentType, b.componentType);
    if (!a.sparse.isSparse) {
      EXPECT_EQ(accessor_bytes(src, int(i)), accessor_bytes(dst, int(i))) << "accessor " << i;
    }
  }

  // 3. The new data: TEXCOORD_1 holds exactly the UVs given, the page is in extras.kiln.page.
  for (std::size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const tinygltf::Node& node = dst.nodes[inst.node];
    const tinygltf::Primitive& prim = dst.meshes[node.mesh].primitives[inst.primitive];
    ASSERT_TRUE(prim.attributes.count("TEXCOORD_1")) << inst.name;
    ASSERT_TRUE(prim.attributes.count("TEXCOORD_0")) << inst.name;
    auto bytes = accessor_bytes(dst, prim.attributes.at("TEXCOORD_1"));
    ASSERT_EQ(bytes.size(), updates[i].uv1.size() * sizeof(glm::vec2));
    EXPECT_EQ(std::memcmp(bytes.data(), updates[i].uv1.data(), bytes.size()), 0) << inst.name;
    ASSERT_TRUE(prim.extras.Has("kiln")) << inst.name;
    EXPECT_EQ(prim.extras.Get("kiln").Get("page").GetNumberAsInt(), updates[i].page);
    EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
  }
  // Nodes that shared a mesh now have their own copies.
  std::map<int, int> users;
  for (const auto& inst : scene.instances) {
    if (inst.primitive == 0) ++users[dst.nodes[inst.node].mesh];
  }
  for (const auto& [mesh, count] : users) EXPECT_EQ(count, 1) << "mesh " << mesh << " is still shared";
  ASSERT_TRUE(dst.extras.Has("kiln"));
  const auto& atlas = dst.extras.Get("kiln").Get("atlas");
  EXPECT_EQ(atlas.Get("width").GetNumberAsInt(), 1024);
  EXPECT_EQ(atlas.Get("height").GetNumberAsInt(), 512);
  EXPECT_EQ(atlas.Get("pages").GetNumberAsInt(), 3);
  EXPECT_DOUBLE_EQ(atlas.Get("texel_density").GetNumberAsDouble(), 40.0);
  EXPECT_EQ(atlas.Get("padding").GetNumberAsInt(), 2);
}

}  // namespace kiln::scene::test_roundtrip
