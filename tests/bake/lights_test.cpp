// Ray offsets at any scale, alpha-tested occluders, the importance-sampled environment map, and the
// area lights' sampling against analytic values.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bake_scenes.h"
#include "bake_test_util.h"

namespace kiln::bake::test {
namespace {

constexpr double kPi = std::numbers::pi;

class BakeScale : public ::testing::TestWithParam<float> {};

// The point light over a plane, scaled by s and moved far from the origin: E stays I h/(h² + r²)^{3/2}
// with I scaled by s², and no texel is lost to self-shadowing (acne) or light slipping through.
TEST_P(BakeScale, PointLightOverPlaneAtAnyScale) {
  const float s = GetParam();
  const glm::vec3 offset = glm::vec3(5000.0f, -2000.0f, 3000.0f) * s;
  scene::Scene sc;
  add_material(sc, glm::vec3(0.5f));
  add_quad(sc, 0, offset + glm::vec3(-2, 0, -2) * s, glm::vec3(0, 0, 4) * s, glm::vec3(4, 0, 0) * s, 4);
  // A second plane just under the first: a surface that rays leaving the first must not hit.
  add_quad(sc, 0, offset + glm::vec3(-2, -0.01f, -2) * s, glm::vec3(0, 0, 4) * s, glm::vec3(4, 0, 0) * s, 4, false);
  scene::Light light;
  light.type = scene::LightType::point;
  light.intensity = 10.0f * s * s;
  light.position = offset + glm::vec3(0.3f, 1.0f, -0.2f) * s;
  sc.lights.push_back(light);
  BakeOptions o;
  o.samples = 1;
  o.texel_samples = 1;
  o.bounces = 0;
  const Baked b = baked_ok(sc, 8.0f / s, o);
  std::size_t n = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::dvec3 p = (glm::dvec3(page.position[i]) - glm::dvec3(offset)) / double(s);
    const double h = 1.0 - p.y, r2 = std::pow(p.x - 0.3, 2) + std::pow(p.z + 0.2, 2);
    const double expected = 10.0 * h / std::pow(h * h + r2, 1.5);
    EXPECT_NEAR(page.irradiance[i].r, expected, 2e-3 * expected) << "scale " << s << " at " << p.x << ", " << p.z;
    ++n;
  });
  EXPECT_GT(n, 900u);
  EXPECT_EQ(b.maps.stats.invalid_texels, 0u);
}

INSTANTIATE_TEST_SUITE_P(Scales, BakeScale, ::testing::Values(0.001f, 1.0f, 1000.0f), [](const auto& test_info) {
  return test_info.param < 0.01f   ? std::string("millimetres")
         : test_info.param > 10.0f ? std::string("kilometres")
                                   : std::string("metres");
});

TEST(BakeLights, AlphaMaskedOccluderCastsAShadowOnlyWhereOpaque) {
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  // An occluder at y = 1 whose texture is transparent on its −x half and opaque on its +x half.
  scene::Image img;
  img.name = "mask";
  img.width = 4;
  img.height = 1;
  img.texels = {glm::vec4(1, 1, 1, 0), glm::vec4(1, 1, 1, 0), glm::vec4(1, 1, 1, 1), glm::vec4(1, 1, 1, 1)};
  s.images.push_back(img);
  scene::Material leaf;
  leaf.name = "leaf";
  leaf.metallic = 0.0f;
  leaf.alpha_mode = scene::AlphaMode::mask;
  leaf.alpha_cutoff = 0.5f;
  leaf.base_color_texture.image = 0;
  leaf.base_color_texture.wrap_s = leaf.base_color_texture.wrap_t = scene::WrapMode::clamp_to_edge;
  leaf.double_sided = true;
  s.materials.push_back(leaf);
  add_quad(s, 0, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 4);  // the floor
  add_quad(s, 1, {-1, 1, -1}, {0, 0, 2}, {2, 0, 0}, 1, false);
  auto& occluder = s.instances.back();
  for (const auto& p : occluder.positions) occluder.uv0.push_back({(p.x + 1.0f) / 2.0f, 0.5f});
  scene::Light sun;
  sun.type = scene::LightType::directional;
  sun.intensity = 2.0f;
  sun.direction = {0, -1, 0};
  s.lights.push_back(sun);
  BakeOptions o;
  o.samples = 1;
  o.texel_samples = 1;
  o.bounces = 0;
  const Baked b = baked_ok(s, 8.0f, o);
  std::size_t holes = 0, shadows = 0;
  for_valid_texels(b.maps, [&](const Page& page, std::size_t i) {
    const glm::vec3 p = page.position[i];
    if (std::fabs(p.z) > 0.9f || std::fabs(p.x) > 0.9f || std::fabs(p.x) < 0.2f) return;
    if (p.x < 0) {
      EXPECT_FLOAT_EQ(page.irradiance[i].g, 2.0f) << "the sun goes through the transparent half at " << p.x;
      ++holes;
    } else {
      EXPECT_EQ(page.irradiance[i].g, 0.0f) << "the opaque half casts a shadow at " << p.x;
      ++shadows;
    }
  });
  EXPECT_GT(holes, 50u);
  EXPECT_GT(shadows, 50u);
}

// A sky gradient with a small bright sun: the irradiance of an upward plane by brute force over the
// map's texels (each split 8 × 8 for the cosine) against the bake, whose noise is measured from two seeds.
TEST(BakeLights, EnvironmentMapIsImportanceSampledWithoutBias) {
  auto env = std::make_shared<probes::EquirectMap>();
  env->width = 64;
  env->height = 32;
  env->radiance.resize(64 * 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) env->radiance[y * 64 + x] = glm::vec3(0.2f + 0.02f * y, 0.3f, 0.5f - 0.01f * y);
  env->radiance[6 * 64 + 20] = glm::vec3(2000.0f, 1800.0f, 1500.0f);  // the sun, one texel
  double expected = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x)
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx) {
          const double v0 = (y + sy / 8.0) / 32, v1 = (y + (sy + 1) / 8.0) / 32;
          const double theta0 = kPi * v0, theta1 = kPi * v1;
          const glm::vec3 d = probes::equirect_to_direction({float((x + (sx + 0.5) / 8) / 64), float((v0 + v1) / 2)});
          const double omega = (2 * kPi / 64 / 8) * (std::cos(theta0) - std::cos(theta1));
          expected += env->radiance[y * 64 + x].g * std::max(0.0f, d.y) * omega;
        }
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0}, 2);
  auto bake = [&](std::uint32_t seed) {
    BakeOptions o;
    o.samples = 256;
    o.bounces = 0;
    o.seed = seed;
    o.environment = env;
    return baked_ok(s, 8.0f, o);
  };
  const Baked a = bake(1), b = bake(2);
  double sum = 0, diff2 = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.maps.pages[0].state.size(); ++i) {
    if (a.maps.pages[0].state[i] != TexelState::valid) continue;
    const double ea = a.maps.pages[0].irradiance[i].g, eb = b.maps.pages[0].irradiance[i].g;
    sum += ea;
    diff2 += (ea - eb) * (ea - eb);
    ++n;
  }
  ASSERT_GT(n, 200u);
  const double sigma = std::sqrt(diff2 / (2.0 * n));
  EXPECT_NEAR(sum / n, expected, 5.0 * sigma / std::sqrt(double(n)) + 1e-4 * expected) << "texel sigma " << sigma;
  // Importance sampling keeps the one-texel sun from turning into fireflies: a few percent per texel.
  EXPECT_LT(sigma, 0.05 * expected);
}

// Rectangle, disk and tube lights against E from a brute-force quadrature of their surface.
double quadrature(const AreaLight& l, const glm::dvec3& p, const glm::dvec3& n) {
  double e = 0;
  const int N = 160;
  auto add = [&](const glm::dvec3& x, const glm::dvec3& nl, double area) {
    const glm::dvec3 d = x - p;
    const double d2 = glm::dot(d, d), dist = std::sqrt(d2);
    const glm::dvec3 w = d / dist;
    double cl = -glm::dot(nl, w);
    if (l.two_sided) cl = std::fabs(cl);
    const double cn = glm::dot(n, w);
    if (cl > 0 && cn > 0) e += l.radiance.g * cn * cl / d2 * area;
  };
  if (l.type == AreaLightType::rectangle) {
    const glm::dvec3 nl = glm::normalize(glm::cross(glm::dvec3(l.edge_u), glm::dvec3(l.edge_v)));
    const double area = glm::length(glm::cross(glm::dvec3(l.edge_u), glm::dvec3(l.edge_v))) / (N * N);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
        add(glm::dvec3(l.position) + ((i + 0.5) / N - 0.5) * glm::dvec3(l.edge_u) +
                ((j + 0.5) / N - 0.5) * glm::dvec3(l.edge_v),
            nl, area);
  } else if (l.type == AreaLightType::disk) {
    glm::dvec3 nl = l.normal, t = glm::normalize(glm::cross(nl, glm::dvec3(0.3, 0.5, 0.8))), b = glm::cross(nl, t);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        const double r0 = l.radius * j / N, r1 = l.radius * (j + 1) / N, phi = 2 * kPi * (i + 0.5) / N;
        const double r = 0.5 * (r0 + r1), area = kPi * (r1 * r1 - r0 * r0) / N;
        add(glm::dvec3(l.position) + r * (std::cos(phi) * t + std::sin(phi) * b), nl, area);
      }
  } else {  // tube: the cylinder and both hemispherical caps
    const glm::dvec3 a = l.position, c = l.end, axis = glm::normalize(c - a);
    const double h = glm::length(c - a), r = l.radius;
    glm::dvec3 t = glm::normalize(glm::cross(axis, glm::dvec3(0.3, 0.5, 0.8))), b = glm::cross(axis, t);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        const double phi = 2 * kPi * (i + 0.5) / N;
        const glm::dvec3 nl = std::cos(phi) * t + std::sin(phi) * b;
        add(a + axis * (h * (j + 0.5) / N) + r * nl, nl, 2 * kPi * r * h / (N * N));
      }
    for (int cap = 0; cap < 2; ++cap)
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
          const double z0 = double(j) / N, z1 = double(j + 1) / N, z = 0.5 * (z0 + z1);  // uniform in z
          const double phi = 2 * kPi * (i + 0.5) / N, s = std::sqrt(1 - z * z);
          const glm::dvec3 nl = s * std::cos(phi) * t + s * std::sin(phi) * b + (cap ? z : -z) * axis;
          add((cap ? c : a) + r * nl, nl, 2 * kPi * r * r / (N * N));
        }
  }
  return e;
}

class BakeAreaLight : public ::testing::TestWithParam<AreaLightType> {};

TEST_P(BakeAreaLight, MatchesAQuadratureOfItsSurface) {
  AreaLight l;
  l.type = GetParam();
  l.radiance = glm::vec3(3.0f);
  l.position = {0.2f, 1.0f, -0.1f};
  l.edge_u = {0.6f, 0.0f, 0.0f};
  l.edge_v = {0.0f, 0.2f, 0.5f};  // tilted; emits along cross(u, v)
  if (glm::cross(l.edge_u, l.edge_v).y > 0) std::swap(l.edge_u, l.edge_v);
  l.normal = glm::normalize(glm::vec3(0.2f, -1.0f, 0.1f));
  l.radius = 0.2f;
  l.end = {-0.3f, 1.1f, 0.3f};
  scene::Scene s;
  add_material(s, glm::vec3(0.5f));
  add_quad(s, 0, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0}, 2);
  auto bake = [&](std::uint32_t seed) {
    BakeOptions o;
    o.samples = 256;
    o.texel_samples = 1;
    o.bounces = 0;
    o.seed = seed;
    o.area_lights = {l};
    return baked_ok(s, 4.0f, o);
  };
  const Baked a = bake(1), b = bake(2);
  const double sigma = noise_sigma(a, b);
  double total_error = 0, total = 0;
  for_valid_texels(a.maps, [&](const Page& page, std::size_t i) {
    const double expected = quadrature(l, page.position[i], glm::dvec3(0, 1, 0));
    EXPECT_NEAR(page.irradiance[i].g, expected, 6.0 * sigma + 0.01 * expected)
        << "at " << page.position[i].x << ", " << page.position[i].z;
    total_error += page.irradiance[i].g - expected;
    total += expected;
  });
  EXPECT_GT(total, 0.0);
  EXPECT_LT(std::fabs(total_error) / total, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Types, BakeAreaLight,
                         ::testing::Values(AreaLightType::rectangle, AreaLightType::disk, AreaLightType::tube),
                         [](const auto& test_info) { return std::string(to_string(test_info.param)); });

}  // namespace
}  // namespace kiln::bake::test
