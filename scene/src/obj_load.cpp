// Wavefront OBJ + MTL reader (tinyobjloader). Faces are fan-triangulated (0, i, i+1) as glTF exporters
// do, grouped into one instance per (group, material); Kd → base colour, Ke → emissive radiance,
// d → alpha, map_Kd → base colour texture, Pm/Pr when present.
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "loaders.h"

namespace kiln::scene::detail {

namespace fs = std::filesystem;

namespace {

// tinyobjloader reads "nan" or "inf" as 0, silently: check the vertex lines ourselves first.
Result<void> check_vertex_lines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line.compare(i, 2, "v ") != 0) continue;
    std::istringstream fields(line.substr(i + 2));
    std::string token;
    while (fields >> token) {
      double v = std::strtod(token.c_str(), nullptr);
      std::string lower;
      for (char c : token) lower += char(std::tolower(static_cast<unsigned char>(c)));
      if (!std::isfinite(v) || lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
        return bad_input(path.string(),
                         "line " + std::to_string(number) + ": vertex position '" + token + "' is not finite");
      }
    }
  }
  return {};
}

struct VertexKey {
  int v, n, t;
  bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
  std::size_t operator()(const VertexKey& k) const {
    return std::hash<long long>()((long long)k.v * 73856093LL ^ (long long)k.n * 19349663LL ^
                                  (long long)k.t * 83492791LL);
  }
};

}  // namespace

Result<Scene> load_obj(const fs::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  if (auto r = check_vertex_lines(path); !r) return r.error();

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // we fan-triangulate, the same way glTF converters do
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(file, config) || !reader.Valid()) {
    std::string why = first_line(reader.Error());
    return bad_input(file, why.empty() ? "cannot parse OBJ" : why);
  }
  Scene scene;
  scene.path = path;
  scene.format = SourceFormat::obj;
  scene.files.push_back(path);
  {  // the material libraries tinyobjloader read, for re-bake dependencies
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string word, name;
      if (!(fields >> word) || word != "mtllib") continue;
      while (fields >> name) {
        std::error_code ec;
        const fs::path lib = path.parent_path() / name;
        if (fs::is_regular_file(lib, ec)) scene.files.push_back(lib);
      }
    }
  }
  if (std::string w = first_line(reader.Warning()); !w.empty()) {
    scene.warnings.push_back({"obj_warning", w});
  }
  const auto& attrib = reader.GetAttrib();
  const auto& materials = reader.GetMaterials();
  const std::size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3, nt = attrib.texcoords.size() / 2;

  // Materials; textures are decoded once each.
  std::map<std::string, int> image_of_path;
  for (const auto& om : materials) {
    Material mat;
    mat.name = om.name;
    mat.base_color = glm::vec4(float(om.diffuse[0]), float(om.diffuse[1]), float(om.diffuse[2]), float(om.dissolve));
    mat.metallic = float(om.metallic);
    mat.roughness = om.roughness > 0 ? float(om.roughness) : 1.0f;
    mat.emissive = glm::vec3(float(om.emission[0]), float(om.emission[1]), float(om.emission[2]));
    for (int c = 0; c < 4; ++c)
      mat.base_color[c] = std::isfinite(mat.base_color[c]) ? std::clamp(mat.base_color[c], 0.0f, 1.0f) : 0.0f;
    for (int c = 0; c < 3; ++c)
      mat.emissive[c] = std::isfinite(mat.emissive[c]) ? std::max(mat.emissive[c], 0.0f) : 0.0f;
    mat.metallic = std::isfinite(mat.metallic) ? std::clamp(mat.metallic, 0.0f, 1.0f) : 0.0f;
    mat.roughness = std::isfinite(mat.roughness) ? std::clamp(mat.roughness, 0.0f, 1.0f) : 1.0f;
    if (mat.base_color.a < 1.0f) mat.alpha_mode = AlphaMode::blend;
    if (!om.diffuse_texname.empty()) {
      fs::path tex = path.parent_path() / om.diffuse_texname;
      auto found = image_of_path.find(tex.string());
      if (found != image_of_path.end()) {
        mat.base_color_texture.image = found->second;
      } else {
        Image img;
        img.source = om.diffuse_texname;
        std::vector<unsigned char> bytes;
        std::ifstream in(tex, std::ios::binary);
        if (in) bytes.assign(std::istreambuf_iterator<char>(in), {});
        if (!bytes.empty()) scene.files.push_back(tex);
        if (bytes.empty()) {
          scene.warnings.push_back({"missing_image", "material '" + om.name + "': texture '" + om.diffuse_texname +
                                                         "' could not be read; ignored"});
        } else {
          if (options.decode_images) {
            auto decoded = decode_image(bytes.data(), bytes.size(), true, file, "texture '" + om.diffuse_texname + "'");
            if (!decoded) return decoded.error();
            decoded->source = om.diffuse_texname;
            img = std::move(*decoded);
          }
          int index = int(scene.images.size());
          scene.images.push_back(std::move(img));
          image_of_path[tex.string()] = index;
          mat.base_color_texture.image = index;
        }
      }
    }
    scene.materials.push_back(std::move(mat));
  }
  int default_material = -1;

  std::size_t face_counter = 0;
  for (const auto& shape : reader.GetShapes()) {
    const auto& mesh = shape.mesh;
    // One instance per material used by this shape, in order of first use.
    std::map<int, std::size_t> instance_of_material;
    std::vector<std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash>> vertex_maps;
    std::vector<bool> all_normals, all_uvs;
    std::size_t first_instance = scene.instances.size();
    std::size_t offset = 0;
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++face_counter) {
      const std::size_t fv = mesh.num_face_vertices[f];
      int mat_id = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      if (mat_id >= int(materials.size())) mat_id = -1;
      if (fv < 3) {
        offset += fv;
        continue;
      }
      // Validate the corners before using them.
      for (std::size_t k = 0; k < fv; ++k) {
        const auto& idx = mesh.indices[offset + k];
        if (idx.vertex_index < 0 || std::size_t(idx.vertex_index) >= nv) {
          return bad_input(file, "face " + std::to_string(face_counter + 1) +
                                     (shape.name.empty() ? std::string() : " of '" + shape.name + "'") +
                                     " refers to vertex " + std::to_string(idx.vertex_index + 1) +
                                     ", but the file has " + std::to_string(nv));
        }
        if (idx.normal_index >= 0 && std::size_t(idx.normal_index) >= nn) {
          return bad_input(file, "face " + std::to_string(face_counter + 1) + " refers to normal " +
                                     std::to_string(idx.normal_index + 1) + ", but the file has " + std::to_string(nn));
        }
        if (idx.texcoord_index >= 0 && std::size_t(idx.texcoord_index) >= nt) {
          return bad_input(file, "face " + std::to_string(face_counter + 1) + " refers to texture coordinate " +
                                     std::to_string(idx.texcoord_index + 1) + ", but the file has " +
                                     std::to_string(nt));
        }
      }
      int material = mat_id;
      if (material < 0) {
        if (default_material < 0) {
          default_material = int(scene.materials.size());
          scene.materials.push_back(detail::default_material());
        }
        material = default_material;
      }
      auto [it, inserted] = instance_of_material.try_emplace(material, scene.instances.size());
      if (inserted) {
        Instance inst;
        inst.name = (shape.name.empty() ? path.stem().string() : shape.name) + "/" + scene.materials[material].name;
        inst.material = material;
        scene.instances.push_back(std::move(inst));
        vertex_maps.emplace_back();
        all_normals.push_back(true);
        all_uvs.push_back(true);
      }
      std::size_t local = it->second - first_instance;
      Instance& inst = scene.instances[it->second];
      auto vertex = [&](const tinyobj::index_t& idx) {
        VertexKey key{idx.vertex_index, idx.normal_index, idx.texcoord_index};
        auto [v, added] = vertex_maps[local].try_emplace(key, std::uint32_t(inst.positions.size()));
        if (added) {
          const auto* p = &attrib.vertices[3 * std::size_t(idx.vertex_index)];
          inst.positions.emplace_back(float(p[0]), float(p[1]), float(p[2]));
          if (idx.normal_index >= 0) {
            const auto* n = &attrib.normals[3 * std::size_t(idx.normal_index)];
            glm::vec3 nv3{float(n[0]), float(n[1]), float(n[2])};
            float len = glm::length(nv3);
            inst.normals.push_back(len > 0.0f && std::isfinite(len) ? nv3 / len : glm::vec3(0.0f));
            if (!(len > 0.0f && std::isfinite(len))) all_normals[local] = false;
          } else {
            inst.normals.emplace_back(0.0f);
            all_normals[local] = false;
          }
          if (idx.texcoord_index >= 0) {
            const auto* t = &attrib.texcoords[2 * std::size_t(idx.texcoord_index)];
            inst.uv0.emplace_back(float(t[0]), 1.0f - float(t[1]));  // OBJ's v runs up, glTF's down
          } else {
            inst.uv0.emplace_back(0.0f);
            all_uvs[local] = false;
          }
        }
        return v->second;
      };
      std::uint32_t first = vertex(mesh.indices[offset]);
      for (std::size_t k = 1; k + 1 < fv; ++k) {
        std::uint32_t b = vertex(mesh.indices[offset + k]);
        std::uint32_t c = vertex(mesh.indices[offset + k + 1]);
        inst.indices.insert(inst.indices.end(), {first, b, c});
      }
      offset += fv;
    }
    for (std::size_t local = 0; local < vertex_maps.size(); ++local) {
      Instance& inst = scene.instances[first_instance + local];
      if (!all_normals[local]) inst.normals.clear();
      if (!all_uvs[local]) inst.uv0.clear();
    }
  }
  if (scene.instances.empty()) return bad_input(file, "contains no triangles (no faces with 3 or more vertices)");
  return scene;
}

}  // namespace kiln::scene::detail
