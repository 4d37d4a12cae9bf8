// Scenes with analytic answers for the bake tests and bench/bake, built in code (world space, metres, CCW
// front faces), and the bake of such a scene through the library. No test framework here: a failed bake
// returns an empty Baked with `error` set.
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>
#include <string>

#include "kiln/bake/bake.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/scene/scene.h"

namespace kiln::bake::test {

inline int add_material(scene::Scene& s, glm::vec3 albedo, glm::vec3 emissive = glm::vec3(0.0f),
                        bool double_sided = false) {
  scene::Material m;
  m.name = std::string("m").append(std::to_string(s.materials.size()));
  m.base_color = glm::vec4(albedo, 1.0f);
  m.metallic = 0.0f;
  m.emissive = emissive;
  m.double_sided = double_sided;
  s.materials.push_back(m);
  return int(s.materials.size()) - 1;
}

// A grid of n × n quads from `corner` along edges u and v; its front face is cross(u, v).
inline void add_quad(scene::Scene& s, int material, glm::vec3 corner, glm::vec3 u, glm::vec3 v, int n = 1,
                     bool lightmapped = true) {
  scene::Instance inst;
  inst.name = "quad" + std::to_string(s.instances.size());
  inst.material = material;
  inst.lightmapped = lightmapped;
  const glm::vec3 normal = glm::normalize(glm::cross(u, v));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      inst.positions.push_back(corner + u * (float(i) / n) + v * (float(j) / n));
      inst.normals.push_back(normal);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      inst.indices.insert(inst.indices.end(), {a, b, c, a, c, d});
    }
  s.instances.push_back(std::move(inst));
}

// An axis-aligned box from lo to hi, faces outward (inward = true: facing the inside, a room).
inline void add_box(scene::Scene& s, int material, glm::vec3 lo, glm::vec3 hi, bool inward, int n = 1,
                    bool lightmapped = true) {
  const glm::vec3 d = hi - lo;
  const glm::vec3 X(d.x, 0, 0), Y(0, d.y, 0), Z(0, 0, d.z);
  struct Face {
    glm::vec3 corner, u, v;
  };
  // Outward faces: cross(u, v) points out of the box.
  const Face faces[6] = {{lo, Z, Y}, {lo + X, Y, Z}, {lo, X, Z}, {lo + Y, Z, X}, {lo, Y, X}, {lo + Z, X, Y}};
  for (const Face& f : faces) {
    if (inward)
      add_quad(s, material, f.corner, f.v, f.u, n, lightmapped);
    else
      add_quad(s, material, f.corner, f.u, f.v, n, lightmapped);
  }
}

// An open cylinder around +y (the side only), smooth normals.
inline void add_cylinder(scene::Scene& s, int material, int segments, float radius, float height, int rows = 4) {
  scene::Instance inst;
  inst.name = "cylinder";
  inst.material = material;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= segments; ++i) {
      const float a = float(2.0 * M_PI * i / segments);
      const glm::vec3 n(std::cos(a), 0.0f, -std::sin(a));
      inst.positions.push_back(glm::vec3(radius * n.x, height * j / rows, radius * n.z));
      inst.normals.push_back(n);
    }
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = j * (segments + 1) + i, b = a + 1, c = a + segments + 2, d = a + segments + 1;
      inst.indices.insert(inst.indices.end(), {a, b, c, a, c, d});
    }
  // The seam column repeats the first: weld it so the surface is closed around.
  for (auto& idx : inst.indices)
    if (idx % (segments + 1) == std::uint32_t(segments)) idx -= segments;
  s.instances.push_back(std::move(inst));
}

struct Baked {
  SceneAtlas atlas;
  Lightmaps maps;
  std::string error;  // empty on success
};

inline Baked bake_scene(const scene::Scene& s, float texels_per_metre, const BakeOptions& options) {
  atlas::AtlasOptions ao;
  ao.texel_density = texels_per_metre;
  ao.padding = 2;
  auto sa = build_scene_atlas(s, ao);
  if (!sa) return {{}, {}, sa.error().message};
  auto maps = bake_lightmaps(s, sa->atlas, sa->instance_of_mesh, options);
  if (!maps) return {{}, {}, maps.error().message};
  return {std::move(*sa), std::move(*maps), {}};
}

// Every valid texel: (page, index).
template <class F>
void for_valid_texels(const Lightmaps& maps, F f) {
  for (std::size_t p = 0; p < maps.pages.size(); ++p)
    for (std::size_t i = 0; i < maps.pages[p].state.size(); ++i)
      if (maps.pages[p].state[i] == TexelState::valid) f(maps.pages[p], i);
}

}  // namespace kiln::bake::test
