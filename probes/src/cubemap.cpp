// Cube maps: the face conventions of docs/formats.md, exact texel solid angles, and area-averaging resampling
// between equirectangular maps and cube maps.
#include "kiln/probes/cubemap.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

namespace kiln::probes {

namespace {

// A point (a, b) on a face plane at distance 1, for Driscoll's corner formula.
double corner_area(double a, double b) { return std::atan2(a * b, std::sqrt(a * a + b * b + 1.0)); }

// The cube texel that holds direction d (nearest; callers average many sub-samples).
glm::vec3 sample_cube_nearest(const CubeMap& cube, const glm::vec3& d) {
  glm::vec2 st;
  int face = cube_face(d, st);
  int x = std::clamp(int(st.x * cube.size), 0, cube.size - 1), y = std::clamp(int(st.y * cube.size), 0, cube.size - 1);
  return cube.at(face, x, y);
}

}  // namespace

CubeMap make_cube(int size, glm::vec3 value) {
  CubeMap c;
  c.size = size;
  for (auto& f : c.faces) f.assign(std::size_t(size) * size, value);
  return c;
}

int cube_face(const glm::vec3& d, glm::vec2& st) {
  const float ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  int face;
  float ma, sc, tc;
  if (ax >= ay && ax >= az) {
    face = d.x >= 0 ? 0 : 1;
    ma = ax;
    sc = d.x >= 0 ? -d.z : d.z;
    tc = -d.y;
  } else if (ay >= az) {
    face = d.y >= 0 ? 2 : 3;
    ma = ay;
    sc = d.x;
    tc = d.y >= 0 ? d.z : -d.z;
  } else {
    face = d.z >= 0 ? 4 : 5;
    ma = az;
    sc = d.z >= 0 ? d.x : -d.x;
    tc = -d.y;
  }
  st = glm::vec2((sc / ma + 1.0f) * 0.5f, (tc / ma + 1.0f) * 0.5f);
  return face;
}

glm::vec3 cube_direction(int face, const glm::vec2& st) {
  const float sc = 2.0f * st.x - 1.0f, tc = 2.0f * st.y - 1.0f;
  glm::vec3 d;
  switch (face) {
    case 0: d = glm::vec3(1.0f, -tc, -sc); break;
    case 1: d = glm::vec3(-1.0f, -tc, sc); break;
    case 2: d = glm::vec3(sc, 1.0f, tc); break;
    case 3: d = glm::vec3(sc, -1.0f, -tc); break;
    case 4: d = glm::vec3(sc, -tc, 1.0f); break;
    default: d = glm::vec3(-sc, -tc, -1.0f); break;
  }
  return glm::normalize(d);
}

glm::vec3 texel_direction(const CubeMap& cube, int face, int x, int y) {
  return cube_direction(face, glm::vec2((x + 0.5f) / cube.size, (y + 0.5f) / cube.size));
}

double texel_solid_angle(const CubeMap& cube, int x, int y) {
  const double inv = 2.0 / cube.size;
  const double x0 = x * inv - 1.0, x1 = (x + 1) * inv - 1.0, y0 = y * inv - 1.0, y1 = (y + 1) * inv - 1.0;
  return corner_area(x0, y0) - corner_area(x0, y1) - corner_area(x1, y0) + corner_area(x1, y1);
}

glm::vec3 sample(const EquirectMap& map, const glm::vec3& d) {
  const glm::vec2 uv = direction_to_equirect(d);
  const float fx = uv.x * map.width - 0.5f, fy = uv.y * map.height - 0.5f;
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float tx = fx - x0, ty = fy - y0;
  auto texel = [&](int x, int y) {
    x = ((x % map.width) + map.width) % map.width;  // seamless across the ±π meridian
    y = std::clamp(y, 0, map.height - 1);
    return map.at(x, y);
  };
  return (1 - ty) * ((1 - tx) * texel(x0, y0) + tx * texel(x0 + 1, y0)) +
         ty * ((1 - tx) * texel(x0, y0 + 1) + tx * texel(x0 + 1, y0 + 1));
}

CubeMap equirect_to_cube(const EquirectMap& map, int size) {
  CubeMap cube = make_cube(size);
  // A face texel spans 90°/size; a source texel 360°/width: sub-sample at least that finely.
  const int sub = std::max(1, int(std::ceil(double(map.width) / (4.0 * size))));
  tbb::parallel_for(0, 6 * size, [&](int row) {
    const int face = row / size, y = row % size;
    for (int x = 0; x < size; ++x) {
      glm::dvec3 sum(0.0);
      double weight = 0.0;
      for (int j = 0; j < sub; ++j)
        for (int i = 0; i < sub; ++i) {
          const glm::vec2 st((x + (i + 0.5f) / sub) / size, (y + (j + 0.5f) / sub) / size);
          const glm::vec3 d = cube_direction(face, st);
          // Weight each sub-sample by its solid angle on the face plane: dω ∝ 1 / (1 + a² + b²)^{3/2}.
          const double a = 2.0 * st.x - 1.0, b = 2.0 * st.y - 1.0, w = std::pow(1.0 + a * a + b * b, -1.5);
          sum += glm::dvec3(sample(map, d)) * w;
          weight += w;
        }
      cube.at(face, x, y) = glm::vec3(sum / weight);
    }
  });
  return cube;
}

EquirectMap cube_to_equirect(const CubeMap& cube, int width, int height) {
  EquirectMap map = constant_equirect(width, height, glm::vec3(0.0f));
  const int sub = std::max(1, int(std::ceil(4.0 * cube.size / double(width))));
  tbb::parallel_for(0, height, [&](int y) {
    for (int x = 0; x < width; ++x) {
      glm::dvec3 sum(0.0);
      double weight = 0.0;
      for (int j = 0; j < sub; ++j) {
        const double v = (y + (j + 0.5) / sub) / height, w = std::sin(M_PI * v);  // dω ∝ sin θ
        for (int i = 0; i < sub; ++i) {
          const glm::vec2 uv(float((x + (i + 0.5) / sub) / width), float(v));
          sum += glm::dvec3(sample_cube_nearest(cube, equirect_to_direction(uv))) * w;
          weight += w;
        }
      }
      map.radiance[std::size_t(y) * width + x] = glm::vec3(weight > 0.0 ? sum / weight : glm::dvec3(0.0));
    }
  });
  return map;
}

}  // namespace kiln::probes
