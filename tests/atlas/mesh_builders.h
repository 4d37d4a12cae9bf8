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
  for (int i = 0; i < segments; ++i) m.tri(glm::vec3(0, 0, 0), ring(i + 1, 0), ring(i, 0));  // bottom, -y
  for (int i = 0; i < segments; ++i) m.tri(glm::vec3(0, height, 0), ring(i, height), ring(i + 1, height));  // top, +y
  cap_triangles = m.triangles();
  for (int i = 0; i < segments; ++i) m.quad(ring(i, 0), ring(i + 1, 0), ring(i + 1, height), ring(i, height));
  return m;
}

// An axis-aligned box of `size` metres centred on `centre`, flat-shaded.
inline Mesh box(glm::vec3 size, glm::vec3 centre) {
  Mesh m = cube(1.0f);
  for (auto& p : m.positions) p = centre + (p - glm::vec3(0.5f)) * size;
  return m;
}

// splitmix64 (Steele, Lea, Flood 2014), as bench/atlas/make_cases.py has it.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = state += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (double(next() >> 11) * 0x1.0p-53); }
};

// bench/atlas's city_block case: a 200 m × 200 m ground (one quad) and 150 boxes with sides of 2–20 m
// standing on it, one mesh each (make_cases.py's city_block_boxes(): the same seed, the same boxes).
inline std::vector<Mesh> city_block() {
  std::vector<Mesh> meshes{plane(1, 200.0f)};
  for (auto& p : meshes[0].positions) p -= glm::vec3(100.0f, 0.0f, 100.0f);
  SplitMix64 rng{20261221};
  for (int k = 0; k < 150; ++k) {
    const double w = rng.uniform(2.0, 20.0), h = rng.uniform(2.0, 20.0), d = rng.uniform(2.0, 20.0);
    const double x = rng.uniform(-90.0, 90.0), z = rng.uniform(-90.0, 90.0);
    meshes.push_back(box(glm::vec3(float(w), float(h), float(d)), glm::vec3(float(x), float(h / 2), float(z))));
  }
  return meshes;
}

}  // namespace kiln::atlas::test
