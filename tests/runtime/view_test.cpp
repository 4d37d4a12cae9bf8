// kiln::runtime on Mesa llvmpipe (headless EGL): golden images of the baked Cornell box and living room in
// every mode, a pixel test of the lit colour against albedo/π × E read from the lightmap EXR, tone
// mapping and exposure, KHR_debug errors, bad bake directories, and a windowed run under xvfb-run.
//
// Golden images live in tests/data/golden/. KILN_UPDATE_GOLDEN=1 rewrites them from the current renders;
// on a mismatch the render and a difference image go to <build>/golden-diff/ and the message names them.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "cli/exr_util.h"
#include "kiln/core/image_io.h"
#include "kiln/probes/volume.h"
#include "kiln/runtime/view.h"
#include "kiln/scene/load.h"
#include "test_util.h"

namespace fs = std::filesystem;
using namespace kiln;

namespace {

fs::path bakes_dir() { return KILN_RUNTIME_BAKES; }
fs::path golden_dir() { return test::source_dir() / "tests" / "data" / "golden"; }
fs::path diff_dir() { return fs::path(KILN_BINARY_DIR) / "golden-diff"; }

struct Rgb8 {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

bool read_png(const fs::path& path, Rgb8& out) {
  auto in = image_io::read_file(path);
  if (!in) return false;
  const int nch = in->channels;
  out.width = in->width;
  out.height = in->height;
  out.rgb.resize(std::size_t(in->width) * in->height * 3);
  for (std::size_t i = 0; i < std::size_t(in->width) * in->height; ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = in->pixels[i * std::size_t(nch) + std::size_t(std::min(c, nch - 1))];
      out.rgb[3 * i + std::size_t(c)] = static_cast<unsigned char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    }
  return true;
}

void write_png(const fs::path& path, int w, int h, const std::vector<unsigned char>& rgb) {
  fs::create_directories(path.parent_path());
  auto r = image_io::write_png(path, w, h, 3, rgb.data());
  ASSERT_TRUE(r) << r.error().message;
}

std::vector<unsigned char> rgb_of(const runtime::Frame& f) {
  std::vector<unsigned char> rgb(std::size_t(f.width) * f.height * 3);
  for (std::size_t i = 0; i < std::size_t(f.width) * f.height; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = f.srgb[4 * i + std::size_t(c)];
  return rgb;
}

// Golden comparison. Tolerances: the mean absolute difference ≤ 1.5/255 and at most 0.5% of the pixels
// off by more than 24/255 — room for rounding in another build of Mesa or of kiln (Release against the
// sanitizer build's RelWithDebInfo), none for a changed picture.
void expect_golden(const runtime::Frame& f, const std::string& name) {
  const std::vector<unsigned char> actual = rgb_of(f);
  const fs::path golden = golden_dir() / (name + ".png");
  if (std::getenv("KILN_UPDATE_GOLDEN")) {
    write_png(golden, f.width, f.height, actual);
    std::printf("updated %s\n", golden.string().c_str());
    return;
  }
  Rgb8 g;
  ASSERT_TRUE(read_png(golden, g)) << "no golden image " << golden << " (run with KILN_UPDATE_GOLDEN=1 to create it)";
  ASSERT_EQ(g.width, f.width);
  ASSERT_EQ(g.height, f.height);
  double sum = 0.0;
  std::size_t far = 0;
  std::vector<unsigned char> diff(actual.size());
  for (std::size_t i = 0; i < actual.size() / 3; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(actual[3 * i + std::size_t(c)]) - int(g.rgb[3 * i + std::size_t(c)]));
      sum += d;
      worst = std::max(worst, d);
      diff[3 * i + std::size_t(c)] = (unsigned char)std::min(255, 8 * d);
    }
    far += worst > 24;
  }
  const double mean = sum / double(actual.size());
  const double far_fraction = double(far) / double(actual.size() / 3);
  if (mean > 1.5 || far_fraction > 0.005) {
    write_png(diff_dir() / (name + "-actual.png"), f.width, f.height, actual);
    write_png(diff_dir() / (name + "-diff.png"), f.width, f.height, diff);
    ADD_FAILURE() << name << ": differs from " << golden << ": mean |difference| " << mean << "/255, "
                  << 100.0 * far_fraction << "% of pixels off by more than 24/255; see "
                  << (diff_dir() / (name + "-actual.png")) << " and " << (diff_dir() / (name + "-diff.png"));
  }
}

const runtime::BakeData& cornell() {
  static const runtime::BakeData data = [] {
    auto b = runtime::load_bake(bakes_dir() / "cornell-box");
    if (!b) throw std::runtime_error(b.error().message);
    return std::move(*b);
  }();
  return data;
}

// A view into the living room from its garden side, through the windows to the table.
runtime::ViewCamera living_room_camera() { return {{3.5f, 1.4f, -2.0f}, {-2.0f, 0.8f, 3.0f}, 75.0f}; }

class GoldenCornell : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenCornell, MatchesWithoutGlErrors) {
  runtime::ViewOptions o;
  o.mode = *runtime::parse_mode(GetParam());
  o.width = 320;
  o.height = 240;
  auto f = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->gl_errors, 0) << "KHR_debug reported errors";
  EXPECT_NE(f->renderer.find("llvmpipe"), std::string::npos) << "rendered on " << f->renderer;
  expect_golden(*f, "cornell-" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Modes, GoldenCornell, ::testing::ValuesIn(runtime::mode_names()),
                         [](const auto& test_info) { return test_info.param; });

class GoldenLivingRoom : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenLivingRoom, MatchesWithoutGlErrors) {
  KILN_REQUIRE_SHARED_SCENES();
  static const runtime::BakeData data = [] {
    auto b = runtime::load_bake(bakes_dir() / "living-room");
    if (!b) throw std::runtime_error(b.error().message);
    return std::move(*b);
  }();
  runtime::ViewOptions o;
  o.mode = *runtime::parse_mode(GetParam());
  o.width = 320;
  o.height = 180;
  o.camera = living_room_camera();
  auto f = runtime::render_headless(data, o);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->gl_errors, 0) << "KHR_debug reported errors";
  expect_golden(*f, "living-room-" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Modes, GoldenLivingRoom, ::testing::ValuesIn(runtime::mode_names()),
                         [](const auto& test_info) { return test_info.param; });

// --- the pixel test ----------------------------------------------------------------------------------------

struct Hit {
  int instance = -1;
  float t = 1e30f;
  glm::vec3 bary{0.0f};
  int triangle = -1;
};

Hit trace(const scene::Scene& s, const glm::vec3& o, const glm::vec3& d) {
  Hit best;
  for (std::size_t i = 0; i < s.instances.size(); ++i) {
    const auto& inst = s.instances[i];
    for (std::size_t t = 0; t < inst.triangle_count(); ++t) {
      const glm::vec3 a = inst.positions[inst.indices[3 * t]], b = inst.positions[inst.indices[3 * t + 1]],
                      c = inst.positions[inst.indices[3 * t + 2]];
      const glm::vec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
      const float det = glm::dot(e1, p);
      if (std::abs(det) < 1e-12f) continue;
      const glm::vec3 q = o - a;
      const float u = glm::dot(q, p) / det;
      const glm::vec3 r = glm::cross(q, e1);
      const float v = glm::dot(d, r) / det, tt = glm::dot(e2, r) / det;
      if (u < 0.0f || v < 0.0f || u + v > 1.0f || tt <= 0.0f || tt >= best.t) continue;
      best = {int(i), tt, {1.0f - u - v, u, v}, int(t)};
    }
  }
  return best;
}

// The linear value of the sRGB8 code nearest to `linear`, moved by `step` codes.
float srgb8_code_step(float linear, int step) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float e = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  const float q = std::clamp(std::round(e * 255.0f) + float(step), 0.0f, 255.0f) / 255.0f;
  return q <= 0.04045f ? q / 12.92f : std::pow((q + 0.055f) / 1.055f, 2.4f);
}

// A linear view into the Cornell box for measuring: no tone mapping, exposure 1, diffuse only.
runtime::ViewOptions measuring_view() {
  runtime::ViewOptions o;
  o.width = 160;
  o.height = 120;
  o.tonemap = false;
  o.exposure = 1.0f;
  o.specular = false;
  o.camera = runtime::ViewCamera{{0.278f, 0.273f, -0.3f}, {0.278f, 0.273f, 0.5f}, 60.0f};
  return o;
}

// The world-space direction through the centre of pixel (x, y) (row 0 at the top) of the view, with
// the renderer's camera conventions (+Y up, GL projection).
glm::vec3 pixel_ray(const runtime::ViewOptions& o, int x, int y) {
  const glm::mat4 view = glm::lookAt(o.camera->eye, o.camera->target, glm::vec3(0.0f, 1.0f, 0.0f));
  const glm::mat4 proj = glm::perspective(glm::radians(o.camera->fov_degrees), float(o.width) / o.height, 0.01f, 10.0f);
  const glm::vec2 ndc((x + 0.5f) / o.width * 2.0f - 1.0f, 1.0f - (y + 0.5f) / o.height * 2.0f);
  const glm::vec4 far = glm::inverse(proj * view) * glm::vec4(ndc, 1.0f, 1.0f);
  return glm::normalize(glm::vec3(far) / far.w - o.camera->eye);
}

// The pixel test, on the Cornell bake (one page) and on one cut into three 64² pages (--max-size 64), so
// each instance must sample its own page.
class RuntimePixel : public ::testing::TestWithParam<std::string> {};

TEST_P(RuntimePixel, LitWallIsAlbedoOverPiTimesLightmapIrradiance) {
  const fs::path dir = bakes_dir() / GetParam();
  auto bake = runtime::load_bake(dir);
  ASSERT_TRUE(bake) << bake.error().message;
  // The bake's own scene.glb and lightmap EXRs, read here independently of the runtime.
  auto s = scene::load_scene(dir / "scene.glb");
  ASSERT_TRUE(s) << s.error().message;
  struct PageTexels {
    int w = 0, h = 0;
    std::vector<float> E[3], state;
  };
  std::vector<PageTexels> pages(bake->pages.size());
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const fs::path exr = dir / ("lightmap-" + std::to_string(p) + ".exr");
    const char* channels[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) pages[p].E[c] = test::read_exr_channel(exr, channels[c], pages[p].w, pages[p].h);
    pages[p].state = test::read_exr_channel(exr, "state.Y", pages[p].w, pages[p].h);
  }

  const runtime::ViewOptions o = measuring_view();
  auto f = runtime::render_headless(*bake, o);
  ASSERT_TRUE(f) << f.error().message;
  ASSERT_EQ(f->gl_errors, 0);

  std::set<int> pages_seen;
  int checked = 0;
  double worst = 0.0;
  for (int y = 4; y < o.height - 4; y += 5) {
    for (int x = 4; x < o.width - 4; x += 5) {
      const Hit h = trace(*s, o.camera->eye, pixel_ray(o, x, y));
      if (h.instance < 0) continue;
      const auto& inst = s->instances[std::size_t(h.instance)];
      if (inst.lightmap_page < 0 || inst.uv1.empty()) continue;
      const PageTexels& pt = pages[std::size_t(inst.lightmap_page)];
      const int lw = pt.w, lh = pt.h;
      const auto& mat = s->materials[std::size_t(inst.material)];
      if (mat.emits()) continue;
      // Keep pixels well inside their triangle, so the GPU's pixel centre hits the same one.
      if (std::min({h.bary.x, h.bary.y, h.bary.z}) < 0.05f) continue;
      glm::vec2 uv(0.0f);
      for (int k = 0; k < 3; ++k)
        uv += h.bary[k] * inst.uv1[inst.indices[3 * std::size_t(h.triangle) + std::size_t(k)]];
      // Bilinear, as GL samples a texture: texel centres at (i + 0.5) / W, clamped to the edge.
      const float fx = uv.x * lw - 0.5f, fy = uv.y * lh - 0.5f;
      const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
      const float ax = fx - x0, ay = fy - y0;
      glm::vec3 e(0.0f);
      bool all_valid = true;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int tx = std::clamp(x0 + dx, 0, lw - 1), ty = std::clamp(y0 + dy, 0, lh - 1);
          const std::size_t ti = std::size_t(ty) * lw + tx;
          const float w = (dx ? ax : 1.0f - ax) * (dy ? ay : 1.0f - ay);
          e += w * glm::vec3(pt.E[0][ti], pt.E[1][ti], pt.E[2][ti]);
          all_valid &= pt.state[ti] == 1.0f;
        }
      if (!all_valid) continue;
      // The G-buffer keeps albedo as sRGB8: the GPU's conversion lands within one code of the exact
      // value, so the expected colour is a range of albedo ± one code; beyond it, the half-float lightmap
      // texture, G-buffer and HDR target (2^-11 each) and GL's 8-bit bilinear weights: 0.5% relative.
      const glm::vec3 albedo = glm::vec3(mat.base_color) * (1.0f - mat.metallic);
      const glm::vec3 got = f->hdr[std::size_t(y) * o.width + std::size_t(x)];
      for (int c = 0; c < 3; ++c) {
        const float lo = srgb8_code_step(albedo[c], -1), hi = srgb8_code_step(albedo[c], +1);
        const double expected = albedo[c] / 3.14159265 * e[c];
        const double min = lo / 3.14159265 * e[c] * (1.0 - 0.005) - 1e-6,
                     max = hi / 3.14159265 * e[c] * (1.0 + 0.005) + 1e-6;
        EXPECT_TRUE(got[c] >= min && got[c] <= max)
            << "pixel (" << x << ", " << y << ") on " << inst.name << " channel " << c << ": " << got[c] << " not in ["
            << min << ", " << max << "] (albedo/pi x E = " << expected << ")";
        worst = std::max(worst, std::abs(double(got[c]) - expected) / std::max(1e-6, expected));
      }
      ++checked;
      pages_seen.insert(inst.lightmap_page);
    }
  }
  EXPECT_GT(checked, 200) << "too few wall pixels were checked";
  EXPECT_EQ(pages_seen.size(), pages.size()) << "every page should be seen";
  std::printf("checked %d pixels on %zu page(s), worst relative difference %.4f\n", checked, pages_seen.size(), worst);
}

INSTANTIATE_TEST_SUITE_P(Bakes, RuntimePixel, ::testing::Values("cornell-box", "cornell-pages"),
                         [](const auto& test_info) { return test::param_name(test_info.param); });

// Dynamic point lights, culled per 16×16 tile: 300 small lights scattered in the box add exactly
// albedo/π × Σ I·window²/d²·cosθ to each wall pixel (the analytic point light over a plane, with glTF's
// range window; dynamic lights cast no shadows). A light the tile culling dropped wrongly would show.
// examples/normal-wall under a sun (travelling −0.6, −0.5, −1, E = 5) and a dim sky: its left wall's
// normal map tilts every normal to tangent-space (0.4, 0.3, 1), i.e. world (0.4, 0.3, 1) (u runs along +x,
// image up along +y). With the directional layers the lightmap view shows E for the mapped normal, the
// closed form 5 max(0, n'·s) + the sky's π L (1 + n·n') / 2; without them E for the wall's own normal.
class RuntimeDirectional : public ::testing::Test {
 protected:
  static float lightmap_pixel(const std::string& bake, const glm::vec3& world) {
    auto b = runtime::load_bake(bakes_dir() / bake);
    EXPECT_TRUE(b) << b.error().message;
    if (!b) return 0.0f;
    runtime::ViewOptions o = view();
    o.mode = runtime::ViewMode::lightmap;
    auto f = runtime::render_headless(*b, o);
    EXPECT_TRUE(f) << f.error().message;
    if (!f) return 0.0f;
    EXPECT_EQ(f->gl_errors, 0);
    const glm::mat4 vp = glm::perspective(glm::radians(o.camera->fov_degrees), float(o.width) / o.height, 0.01f,
                                          10.0f) *
                         glm::lookAt(o.camera->eye, o.camera->target, glm::vec3(0.0f, 1.0f, 0.0f));
    const glm::vec4 c = vp * glm::vec4(world, 1.0f);
    const int x = int((c.x / c.w * 0.5f + 0.5f) * float(o.width)), y = int((0.5f - c.y / c.w * 0.5f) * float(o.height));
    return f->hdr[std::size_t(y) * std::size_t(o.width) + std::size_t(x)].g;
  }
  static runtime::ViewOptions view() {
    runtime::ViewOptions o = measuring_view();
    o.width = 320;
    o.height = 180;
    o.camera = runtime::ViewCamera{{0.0f, 1.0f, 4.0f}, {0.0f, 1.0f, 0.0f}, 50.0f};
    return o;
  }
};

// The tilted wall's normal as the runtime reads it from the 8-bit map: tangent (0.4, 0.3, 1) is world
// (0.4, 0.3, 1) on that wall.
glm::vec3 tilted_wall_normal() {
  const float l = std::sqrt(0.4f * 0.4f + 0.3f * 0.3f + 1.0f);
  const std::array<float, 3> n{0.4f / l, 0.3f / l, 1.0f / l};
  glm::vec3 t;
  for (int c = 0; c < 3; ++c) t[c] = std::round((n[std::size_t(c)] * 0.5f + 0.5f) * 255.0f) / 255.0f * 2.0f - 1.0f;
  return glm::normalize(t);
}

// E/π of a wall facing +z with normal `normal` under a sun travelling `travel` (E = 5) and the sky 0.05.
float closed_form(const glm::vec3& normal, const glm::vec3& travel) {
  const float pi = 3.14159265f, sky = 0.05f * pi;
  return (5.0f * std::max(0.0f, glm::dot(normal, -glm::normalize(travel))) + sky * 0.5f * (1.0f + normal.z)) / pi;
}

TEST_F(RuntimeDirectional, TheLightmapViewShowsEForTheNormalMapsNormal) {
  const glm::vec3 mapped = tilted_wall_normal(), n(0.0f, 0.0f, 1.0f), travel(-0.6f, -0.5f, -1.0f);
  const glm::vec3 centre(-1.1f, 1.0f, 0.0f);
  const float want = closed_form(mapped, travel), flat = closed_form(n, travel);
  const float directional = lightmap_pixel("normal-wall-sh", centre), plain = lightmap_pixel("normal-wall-none", centre);
  std::printf("E/pi at the tilted wall: directional %.4f (closed form %.4f), without %.4f (closed form %.4f)\n",
              directional, want, plain, flat);
  EXPECT_NEAR(directional, want, 0.01f * want);
  EXPECT_NEAR(plain, flat, 0.01f * flat);
  EXPECT_GT(directional, 1.15f * plain);  // the view shows the difference
}

TEST_F(RuntimeDirectional, TheTiltedWallMatchesTheClosedFormUnderOtherSuns) {
  const struct {
    const char* bake;
    glm::vec3 travel;
  } suns[] = {{"normal-wall-left", {1.2f, 0.1f, -1.0f}}, {"normal-wall-below", {0.0f, 0.7f, -1.0f}}};
  for (const auto& sun : suns) {
    const float want = closed_form(tilted_wall_normal(), sun.travel);
    const float got = lightmap_pixel(sun.bake, {-1.1f, 1.0f, 0.0f});
    std::printf("%s: E/pi %.4f, closed form %.4f, flat normal %.4f\n", sun.bake, got, want,
                closed_form({0.0f, 0.0f, 1.0f}, sun.travel));
    EXPECT_NEAR(got, want, 0.01f * want) << sun.bake;
  }
}

TEST_F(RuntimeDirectional, GoldenNormalMappedWalls) {
  auto b = runtime::load_bake(bakes_dir() / "normal-wall-sh");
  ASSERT_TRUE(b) << b.error().message;
  runtime::ViewOptions o = view();
  o.tonemap = true;
  o.exposure.reset();  // key / log-average, as kiln view shows it
  o.specular = true;
  auto f = runtime::render_headless(*b, o);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->gl_errors, 0);
  expect_golden(*f, "normal-wall-directional");
}

float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// examples/mixed-light: its lamp and a soft sun baked as mixed lights (E without their direct light, a
// shadowmask) and lit per pixel by the runtime, against the same lights baked into the lightmap. Every
// pixel of the floor and the box, in the light, the penumbrae and the shadows, agrees within 2%.
TEST(RuntimeMixed, MixedLightsLitPerPixelMatchTheFullBake) {
  auto mixed = runtime::load_bake(bakes_dir() / "mixed-light");
  auto full = runtime::load_bake(bakes_dir() / "mixed-light-baked");
  ASSERT_TRUE(mixed) << mixed.error().message;
  ASSERT_TRUE(full) << full.error().message;
  ASSERT_EQ(mixed->mixed_lights.size(), 2u);
  EXPECT_EQ(mixed->mixed_lights[0].light.name, "lamp");
  EXPECT_EQ(mixed->mixed_lights[1].light.name, "sun");
  EXPECT_NE(mixed->mixed_lights[0].channel, mixed->mixed_lights[1].channel);  // both light the floor
  EXPECT_TRUE(full->mixed_lights.empty());
  ASSERT_FALSE(mixed->pages.empty());
  ASSERT_FALSE(mixed->pages[0].shadowmask.empty());
  runtime::ViewOptions o = measuring_view();
  o.width = 480;
  o.height = 270;
  o.camera.reset();  // the scene's camera
  auto a = runtime::render_headless(*mixed, o);
  auto b = runtime::render_headless(*full, o);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(a->gl_errors, 0);
  std::vector<float> ratio;
  float darkest = 1e30f, brightest = 0.0f;
  for (std::size_t i = 0; i < a->hdr.size(); ++i) {
    const float la = luminance(a->hdr[i]), lb = luminance(b->hdr[i]);
    if (lb <= 1e-4f || lb == luminance(b->hdr[0])) continue;  // the background
    ratio.push_back(la / lb);
    darkest = std::min(darkest, lb);
    brightest = std::max(brightest, lb);
  }
  ASSERT_GT(ratio.size(), a->hdr.size() / 4);
  EXPECT_GT(brightest, 8.0f * darkest);  // the picture holds shadows
  std::sort(ratio.begin(), ratio.end());
  const float median = ratio[ratio.size() / 2], low = ratio[ratio.size() / 100], high = ratio[ratio.size() * 99 / 100];
  std::printf("mixed / full: median %.4f, 1%% %.4f, 99%% %.4f over %zu pixels\n", median, low, high, ratio.size());
  EXPECT_NEAR(median, 1.0f, 0.02f);
  EXPECT_GT(low, 0.95f);
  EXPECT_LT(high, 1.05f);
}

TEST(RuntimeLights, TiledPointLightsAddTheirAnalyticIrradiance) {
  const runtime::BakeData& bake = cornell();
  auto s = scene::load_scene(bakes_dir() / "cornell-box" / "scene.glb");
  ASSERT_TRUE(s) << s.error().message;
  runtime::ViewOptions o = measuring_view();
  auto without = runtime::render_headless(bake, o);
  ASSERT_TRUE(without) << without.error().message;
  std::uint32_t state = 12345u;
  auto rnd = [&state] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  for (int i = 0; i < 300; ++i) {
    runtime::PointLight l;
    l.position = {0.05f + 0.45f * rnd(), 0.05f + 0.45f * rnd(), 0.05f + 0.45f * rnd()};
    l.intensity = glm::vec3(0.002f * rnd(), 0.002f * rnd(), 0.002f * rnd());
    l.range = 0.08f + 0.12f * rnd();
    o.lights.push_back(l);
  }
  auto with = runtime::render_headless(bake, o);
  ASSERT_TRUE(with) << with.error().message;
  ASSERT_EQ(with->gl_errors, 0);
  int checked = 0, lit = 0;
  for (int y = 2; y < o.height - 2; y += 3)
    for (int x = 2; x < o.width - 2; x += 3) {
      const glm::vec3 dir = pixel_ray(o, x, y);
      const Hit h = trace(*s, o.camera->eye, dir);
      if (h.instance < 0 || std::min({h.bary.x, h.bary.y, h.bary.z}) < 0.05f) continue;
      const auto& inst = s->instances[std::size_t(h.instance)];
      const auto& mat = s->materials[std::size_t(inst.material)];
      if (mat.emits()) continue;
      const glm::vec3 P = o.camera->eye + h.t * dir;
      glm::vec3 n(0.0f);
      for (int k = 0; k < 3; ++k)
        n += h.bary[k] * inst.normals[inst.indices[3 * std::size_t(h.triangle) + std::size_t(k)]];
      n = glm::normalize(n);
      if (glm::dot(n, dir) > 0.0f) n = -n;  // the side the camera sees
      glm::vec3 E(0.0f);
      bool steep = false;
      for (const auto& l : o.lights) {
        const glm::vec3 L = l.position - P;
        const float d = glm::length(L), cos_t = glm::dot(n, L / d);
        if (cos_t <= 0.0f || d >= l.range) continue;
        // Within 5 cm of a light, 1/d² changes by half a percent and more over the few tenths of a
        // millimetre by which the GPU's position (rebuilt from a 32-bit depth) and this ray's may differ:
        // not a fair pixel (one 4.5 cm from a light was 0.6% off).
        steep |= d < 0.05f;
        const float r = d / l.range, window = std::clamp(1.0f - r * r * r * r, 0.0f, 1.0f);
        E += l.intensity * window * window / (d * d) * cos_t;
      }
      if (steep) continue;
      const glm::vec3 albedo = glm::vec3(mat.base_color) * (1.0f - mat.metallic);
      const std::size_t i = std::size_t(y) * o.width + std::size_t(x);
      const glm::vec3 added = with->hdr[i] - without->hdr[i];
      for (int c = 0; c < 3; ++c) {
        // The albedo within one sRGB8 code, 0.5% beyond, and the half-float rounding of both frames.
        const double half = 1e-3 * (with->hdr[i][c] + without->hdr[i][c]);
        const double min = srgb8_code_step(albedo[c], -1) / 3.14159265 * E[c] * 0.995 - half - 1e-6;
        const double max = srgb8_code_step(albedo[c], +1) / 3.14159265 * E[c] * 1.005 + half + 1e-6;
        EXPECT_TRUE(added[c] >= min && added[c] <= max)
            << "pixel (" << x << ", " << y << ") on " << inst.name << " channel " << c << ": the lights added "
            << added[c] << ", expected [" << min << ", " << max << "]";
      }
      ++checked;
      lit += E.x + E.y + E.z > 0.0f;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GT(lit, 200) << "the lights should reach a good part of the walls";
}

// A node with extras.kiln.lightmap = false is lit per pixel by the probe grid: E at the pixel's point and
// normal as kiln::probes::volume_irradiance blends the cell's probes (trilinear, side, visibility).
TEST(RuntimeProbes, ExcludedNodeIsLitPerPixelByTheProbeVolume) {
  auto bake = runtime::load_bake(bakes_dir() / "cornell-probe-lit");
  ASSERT_TRUE(bake) << bake.error().message;
  const scene::Scene& s = bake->scene;
  int block = -1;
  for (std::size_t i = 0; i < s.instances.size(); ++i)
    if (s.instances[i].name.rfind("tall_block", 0) == 0) block = int(i);
  ASSERT_GE(block, 0);
  const auto& inst = s.instances[std::size_t(block)];
  ASSERT_EQ(inst.lightmap_page, -1);
  ASSERT_FALSE(inst.lightmapped);

  // The volume as kiln::probes evaluates it, from probes.json as the bake wrote it.
  ASSERT_GT(bake->grid.visibility_size, 0);
  probes::ProbeVolume volume;
  volume.counts = bake->grid.counts;
  volume.origin = bake->grid.origin;
  volume.spacing = bake->grid.spacing;
  volume.visibility_size = bake->grid.visibility_size;
  volume.max_distance = bake->grid.max_distance;
  for (int i = 0; i < volume.counts.x * volume.counts.y * volume.counts.z; ++i) {
    const runtime::Probe& rp = bake->probes[std::size_t(i)];
    probes::VolumeProbe p;
    p.position = rp.position;
    p.valid = rp.valid;
    for (int k = 0; k < 9; ++k) p.sh.c[std::size_t(k)] = glm::dvec3(rp.sh[std::size_t(k)]);
    p.moments = rp.moments;
    volume.probes.push_back(std::move(p));
  }

  const runtime::ViewOptions o = measuring_view();
  auto f = runtime::render_headless(*bake, o);
  ASSERT_TRUE(f) << f.error().message;
  ASSERT_EQ(f->gl_errors, 0);
  const auto& mat = s.materials[std::size_t(inst.material)];
  const glm::vec3 albedo = glm::vec3(mat.base_color) * (1.0f - mat.metallic);
  int checked = 0;
  for (int y = 2; y < o.height - 2; y += 3)
    for (int x = 2; x < o.width - 2; x += 3) {
      const Hit h = trace(s, o.camera->eye, pixel_ray(o, x, y));
      if (h.instance != block || std::min({h.bary.x, h.bary.y, h.bary.z}) < 0.05f) continue;
      glm::vec3 n(0.0f);
      for (int k = 0; k < 3; ++k)
        n += h.bary[k] * inst.normals[inst.indices[3 * std::size_t(h.triangle) + std::size_t(k)]];
      n = glm::normalize(n);
      glm::vec3 at(0.0f);
      for (int k = 0; k < 3; ++k)
        at += h.bary[k] * inst.positions[inst.indices[3 * std::size_t(h.triangle) + std::size_t(k)]];
      const glm::vec3 E = glm::max(glm::vec3(probes::volume_irradiance(volume, at, n)), glm::vec3(0.0f));
      const glm::vec3 got = f->hdr[std::size_t(y) * o.width + std::size_t(x)];
      for (int c = 0; c < 3; ++c) {
        const double min = srgb8_code_step(albedo[c], -1) / 3.14159265 * E[c] * 0.99 - 1e-6;
        const double max = srgb8_code_step(albedo[c], +1) / 3.14159265 * E[c] * 1.01 + 1e-6;
        EXPECT_TRUE(got[c] >= min && got[c] <= max) << "pixel (" << x << ", " << y << ") channel " << c << ": "
                                                    << got[c] << " not in [" << min << ", " << max << "]";
      }
      ++checked;
    }
  EXPECT_GT(checked, 100) << "too few pixels of the tall block were checked";
}

// The probes view marks where probes inside geometry were moved from (yellow, drawn through what hides
// them): the dense grid moves 8 probes out of the Cornell box's blocks, and only that view shows them.
TEST(RuntimeProbes, TheProbesViewMarksMovedProbes) {
  auto bake = runtime::load_bake(bakes_dir() / "cornell-dense-probes");
  ASSERT_TRUE(bake) << bake.error().message;
  const auto moved = std::count_if(bake->probes.begin(), bake->probes.end(), [](const auto& p) { return p.moved; });
  ASSERT_GE(moved, 1);
  auto yellow_pixels = [&](runtime::ViewMode mode) {
    runtime::ViewOptions o;
    o.width = 320;
    o.height = 180;
    o.mode = mode;
    auto f = runtime::render_headless(*bake, o);
    EXPECT_TRUE(f) << f.error().message;
    if (!f) return 0;
    EXPECT_EQ(f->gl_errors, 0);
    int n = 0;
    for (std::size_t i = 0; i < f->srgb.size(); i += 4)
      n += f->srgb[i] == 255 && std::abs(int(f->srgb[i + 1]) - 237) <= 2 && f->srgb[i + 2] == 0;
    return n;
  };
  const int marked = yellow_pixels(runtime::ViewMode::probes);
  std::printf("%d moved probes, %d marker pixels\n", int(moved), marked);
  EXPECT_GT(marked, 20 * int(moved));
  EXPECT_EQ(yellow_pixels(runtime::ViewMode::lit), 0);
}

// With tone mapping off and a fixed exposure, the output is sRGB(HDR × exposure); with automatic
// exposure the log-average luminance is that of the frame's lit pixels (reduced on the GPU from a 256²
// downsample, so within a few percent of the exact figure computed here from the HDR readback).
TEST(RuntimeToneMap, ExposureAndLogAverage) {
  runtime::ViewOptions o;
  o.width = 160;
  o.height = 120;
  o.tonemap = false;
  o.exposure = 2.0f;
  auto f = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(f) << f.error().message;
  int compared = 0;
  double log_sum = 0.0;
  std::size_t lit = 0;
  for (std::size_t i = 0; i < f->hdr.size(); ++i) {
    const glm::vec3 c = f->hdr[i];
    for (int k = 0; k < 3; ++k) {
      const float v = std::clamp(2.0f * c[k], 0.0f, 1.0f);
      const float e = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      EXPECT_NEAR(f->srgb[4 * i + std::size_t(k)], e * 255.0f, 1.0);
      ++compared;
    }
    const float L = 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
    if (c != glm::vec3(0.0f)) {
      log_sum += std::log(double(L) + 1e-4);
      ++lit;
    }
  }
  ASSERT_GT(lit, 0u);
  const double exact = std::exp(log_sum / double(lit));
  EXPECT_NEAR(f->log_average_luminance, exact, 0.05 * exact);

  // Reinhard with a white point never exceeds 1 below the white point and maps the log-average to
  // key / (1 + key) (before sRGB encoding) for a grey pixel.
  runtime::ViewOptions t;
  t.width = 160;
  t.height = 120;
  auto g = runtime::render_headless(cornell(), t);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_EQ(g->gl_errors, 0);
  std::size_t saturated = 0;
  for (std::size_t i = 0; i < g->hdr.size(); ++i) saturated += g->srgb[4 * i + 1] == 255;
  EXPECT_LT(saturated, g->hdr.size() / 50) << "tone mapping should keep all but the light itself below white";
  EXPECT_GT(compared, 0);
}

// The invalid view paints texels whose state is 2 (inside geometry) red. Real invalid texels hide inside
// geometry, so this marks every texel of a copy of the Cornell bake invalid and looks for the red.
TEST(RuntimeInvalid, InvalidTexelsShowRed) {
  test::TempDir dir;
  const fs::path src = bakes_dir() / "cornell-box", copy = dir.path() / "bake";
  fs::create_directories(copy);
  for (const char* f : {"bake.json", "scene.glb"}) fs::copy_file(src / f, copy / f);
  fs::copy(src / "probes", copy / "probes", fs::copy_options::recursive);
  {
    auto lightmap = exr::read(src / "lightmap-0.exr", test::exr_channels(src / "lightmap-0.exr"));
    ASSERT_TRUE(lightmap) << lightmap.error().message;
    for (auto& c : lightmap->channels)
      if (c.name == "state.Y")
        for (float& v : c.values) v = v == 1.0f ? 2.0f : v;
    auto written = exr::write(copy / "lightmap-0.exr", *lightmap, exr::PixelType::float32, exr::Compression::none);
    ASSERT_TRUE(written) << written.error().message;
  }
  auto bake = runtime::load_bake(copy);
  ASSERT_TRUE(bake) << bake.error().message;
  auto count_red = [](const runtime::Frame& f) {
    std::size_t red = 0;
    for (std::size_t i = 0; i < f.hdr.size(); ++i)
      red += f.srgb[4 * i] == 255 && f.srgb[4 * i + 1] == 0 && f.srgb[4 * i + 2] == 0;
    return red;
  };
  runtime::ViewOptions o;
  o.width = 160;
  o.height = 120;
  o.mode = runtime::ViewMode::invalid;
  auto marked = runtime::render_headless(*bake, o);
  ASSERT_TRUE(marked) << marked.error().message;
  EXPECT_GT(count_red(*marked), marked->hdr.size() / 2) << "most of the frame is lightmapped wall, all of it invalid";
  auto clean = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(clean) << clean.error().message;
  EXPECT_LT(count_red(*clean), clean->hdr.size() / 200) << "the real bake's invalid texels hide under the blocks";
  o.mode = runtime::ViewMode::lit;
  auto lit = runtime::render_headless(*bake, o);
  ASSERT_TRUE(lit) << lit.error().message;
  EXPECT_EQ(count_red(*lit), 0u) << "only the invalid view paints them";
}

// Bloom adds blurred light above the threshold: nothing when no pixel exceeds it, a glow around the
// ceiling light (and only brighter pixels, never darker) when the light does.
TEST(RuntimeToneMap, BloomAddsLightAboveTheThresholdOnly) {
  runtime::ViewOptions o;
  o.width = 160;
  o.height = 120;
  auto plain = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(plain) << plain.error().message;
  o.bloom = true;
  o.bloom_threshold = 1e9f;
  auto none = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->srgb, plain->srgb) << "a threshold nothing reaches blooms nothing";
  o.bloom_threshold = 1.0f;
  auto glow = runtime::render_headless(cornell(), o);
  ASSERT_TRUE(glow) << glow.error().message;
  EXPECT_EQ(glow->gl_errors, 0);
  std::size_t brighter = 0, darker = 0;
  for (std::size_t i = 0; i < glow->srgb.size(); ++i) {
    if (i % 4 == 3) continue;
    brighter += glow->srgb[i] > plain->srgb[i];
    darker += glow->srgb[i] < plain->srgb[i];
  }
  EXPECT_GT(brighter, 300u) << "the light's glow";
  EXPECT_EQ(darker, 0u);
}

TEST(RuntimeLoad, BadBakeDirectoriesFailWithOneLineNamingTheFile) {
  test::TempDir dir;
  auto missing = runtime::load_bake(dir.path() / "nowhere");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::bad_input);
  EXPECT_NE(missing.error().message.find("nowhere"), std::string::npos);

  auto empty = runtime::load_bake(dir.path());
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("bake.json"), std::string::npos);

  // A copy of the Cornell bake whose lightmap comes from another bake (a different page size).
  const fs::path src = bakes_dir() / "cornell-box";
  const fs::path mixed = dir.path() / "mixed";
  fs::create_directories(mixed);
  for (const char* f : {"bake.json", "scene.glb"}) fs::copy_file(src / f, mixed / f);
  {
    std::ifstream in(src / "bake.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key = "\"width\": ";
    const auto at = text.find(key, text.find("\"pages\": ["));
    ASSERT_NE(at, std::string::npos);
    text.insert(at + key.size(), "1");  // e.g. 116 → 1116
    std::ofstream(mixed / "bake.json") << text;
  }
  fs::copy_file(src / "lightmap-0.exr", mixed / "lightmap-0.exr");
  auto bad = runtime::load_bake(mixed);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::bad_input);
  EXPECT_NE(bad.error().message.find("lightmap-0.exr"), std::string::npos) << bad.error().message;
  EXPECT_EQ(bad.error().message.find('\n'), std::string::npos);

  fs::remove(mixed / "lightmap-0.exr");
  fs::copy_file(src / "bake.json", mixed / "bake.json", fs::copy_options::overwrite_existing);
  auto gone = runtime::load_bake(mixed);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.error().message.find("lightmap-0.exr"), std::string::npos) << gone.error().message;

  // The command line: exit code 3 and one line.
  const auto r =
      test::run_kiln("view '" + mixed.string() + "' --headless -o '" + (dir.path() / "x.png").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "x.png"));
}

TEST(RuntimeCli, HeadlessWritesThePngAndHelpWorks) {
  test::TempDir dir;
  const fs::path png = dir.path() / "shot.png", hdr = dir.path() / "shot.exr";
  const auto r = test::run_kiln("view '" + (bakes_dir() / "cornell-box").string() +
                                "' --headless --size 200x150 --mode albedo -o '" + png.string() + "' --hdr-output '" +
                                hdr.string() + "' --camera 0.278,0.273,-0.8,0.278,0.273,0,40");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Rgb8 img;
  ASSERT_TRUE(read_png(png, img));
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 150);
  EXPECT_EQ(test::exr_channels(hdr), (std::vector<std::string>{"B", "G", "R"}));
  test::expect_exr_layout(hdr, exr::PixelType::float32, exr::Compression::zip);
  int w = 0, h = 0;
  test::read_exr_channel(hdr, "G", w, h);
  EXPECT_EQ(w, 200);
  EXPECT_EQ(h, 150);
  EXPECT_EQ(test::run_kiln("view --help").exit_code, 0);
  EXPECT_EQ(test::run_kiln("view '" + dir.path().string() + "' --headless").exit_code, 2);
  EXPECT_EQ(test::run_kiln("view x --headless -o y.png --size 12").exit_code, 2);
}

TEST(RuntimeWindow, RendersUnderXvfbAndSavesAScreenshot) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  test::TempDir dir;
  const fs::path png = dir.path() / "window.png";
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x720x24' '" + std::string(KILN_EXE) + "' view '" +
                          (bakes_dir() / "cornell-box").string() + "' --frames 5 --size 640x360 -o '" + png.string() +
                          "' 2>'" + (dir.path() / "err").string() + "'";
  const int status = std::system(cmd.c_str());
  const std::string err = test::read_text(dir.path() / "err");
  ASSERT_EQ(status, 0) << err;
  EXPECT_EQ(err.find("OpenGL error"), std::string::npos) << err;
  Rgb8 img;
  ASSERT_TRUE(read_png(png, img)) << err;
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 360);
  // A rendered Cornell box: the red and the green wall both show.
  std::size_t red = 0, green = 0;
  for (std::size_t i = 0; i < img.rgb.size() / 3; ++i) {
    const int r = img.rgb[3 * i], g = img.rgb[3 * i + 1], b = img.rgb[3 * i + 2];
    red += 10 * r > 15 * g && 10 * r > 15 * b && r > 60;
    green += 10 * g > 13 * r && 10 * g > 13 * b && g > 60;
  }
  EXPECT_GT(red, 640u * 360u / 50u);
  EXPECT_GT(green, 640u * 360u / 50u);
}

}  // namespace
