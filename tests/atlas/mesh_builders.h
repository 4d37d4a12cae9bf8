// Small meshes for the atlas tests, built in code (world space, metres, CCW outward faces).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace kiln::atlas::test {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<std::uint32_t> indices;
  void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {  // a b c d counter-clockwise
    std::uint32_t i = std::uint32_t(positions.size());
    positions.insert(positions.end(), {a, b, c, d});
    indices.insert(indices.end(), {i, i + 1, i + 2, i, i + 2, i + 3});
  }
  void tri(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    std::uint32_t i = std::uint32_t(positions.size());
    positions.insert(positions.end(), {a, b, c});
    indices.insert(indices.end(), {i, i + 1, i + 2});
  }
  std::size_t triangles() const { return indices.size() / 3; }
};

// A unit cube with split (flat-shaded) vertices, as exporters write it.
inline Mesh cube(float s = 1.0f) {
  Mesh m;
  glm::vec3 p[8] = {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}, {0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}};
  m.quad(p[0], p[3], p[2], p[1]);  // -z
  m.quad(p[4], p[5], p[6], p[7]);  // +z
  m.quad(p[0], p[1], p[5], p[4]);  // -y
  m.quad(p[3], p[7], p[6], p[2]);  // +y
  m.quad(p[0], p[4], p[7], p[3]);  // -x
  m.quad(p[1], p[2], p[6], p[5]);  // +x
  return m;
}

// An n × n grid of quads in the plane y = 0, size metres across.
inline Mesh plane(int n, float size) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.emplace_back(size * i / n, 0.0f, size * j / n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.indices.insert(m.indices.end(), {a, d, c, a, c, b});  // normals +y
    }
  return m;
}

// A closed cylinder around +y: `segments` side quads and two fan caps. Returns the number of cap
// triangles in `caps` (the caps come first in the index list: bottom, then top).
inline Mesh cylinder(int segments, float radius, float height, std::size_t& cap_triangles) {
  Mesh m;
  auto ring = [&](int i, float y) {
    float a = float(2.0 * M_PI * i / segments);
    return glm::vec3(radius * std::cos(a), y, -radius * std::sin(a));
  };
  for (int i = 0; i < segments; ++i) m.tri(glm::vec3(0, 0, 0), ring(i + 1, 0), ring(i, 0));           // bottom, -y
  for (int i = 0; i < segments; ++i) m.tri(glm::vec3(0, height, 0), ring(i, height), ring(i + 1, height));  // top, +y
  cap_triangles = m.triangles();
  for (int i = 0; i < segments; ++i) m.quad(ring(i, 0), ring(i + 1, 0), ring(i + 1, height), ring(i, height));
  return m;
}

}  // namespace kiln::atlas::test
