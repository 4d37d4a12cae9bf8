// `kiln bake --format`: RGBM, RGBD and KTX2 pages beside the EXR, each decoded back and compared with the
// EXR within its encoding's stated error; scene.glb naming (and with --embed carrying) its lightmaps.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "exr_util.h"
#include "kiln/core/image_io.h"
#include "kiln/encode/ktx2.h"
#include "kiln/encode/rgbm.h"
#include "test_util.h"

namespace kiln {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

const std::string kBox = "'" + (test::source_dir() / "examples/cornell-box/cornell-box.gltf").string() + "'";

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The JSON chunk of a .glb.
json glb_json(const fs::path& glb) {
  const std::vector<std::uint8_t> b = read_bytes(glb);
  std::uint32_t length = 0;
  std::memcpy(&length, b.data() + 12, 4);
  return json::parse(std::string(b.begin() + 20, b.begin() + 20 + length));
}

struct Exr {
  int w = 0, h = 0;
  std::vector<float> r, g, b, state;
};

Exr read_page(const fs::path& exr) {
  Exr e;
  e.r = test::read_exr_channel(exr, "R", e.w, e.h);
  e.g = test::read_exr_channel(exr, "G", e.w, e.h);
  e.b = test::read_exr_channel(exr, "B", e.w, e.h);
  e.state = test::read_exr_channel(exr, "state.Y", e.w, e.h);
  return e;
}

std::vector<std::uint8_t> png_bytes(const fs::path& png) {
  const std::vector<std::uint8_t> file = read_bytes(png);
  auto im = image_io::read_memory(file.data(), file.size(), "page.png", true);
  EXPECT_TRUE(im) << png;
  std::vector<std::uint8_t> out;
  if (!im) return out;
  EXPECT_EQ(im->channels, 4);
  for (float v : im->pixels) out.push_back(std::uint8_t(std::lround(v * 255.0f)));
  return out;
}

TEST(CliEncodings, EveryEncodingDecodesToTheExrWithinItsStatedError) {
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  auto r = test::run_kiln("bake " + kBox + " -o '" + out.string() + "' --samples 16 --format rgbm,rgbd,ktx2,exr --mips");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(test::read_text(out / "bake.json"));
  const json& enc = j["pages"][0]["encodings"];
  for (const char* name : {"exr", "rgbm", "rgbd", "ktx2"}) EXPECT_TRUE(enc.contains(name)) << name;
  const Exr exr = read_page(out / "lightmap-0.exr");
  const std::size_t n = exr.r.size();
  std::size_t bright = 0;
  for (const char* name : {"rgbm", "rgbd"}) {
    const auto kind = std::string(name) == "rgbm" ? encode::Rgbx::rgbm : encode::Rgbx::rgbd;
    const float range = enc[name]["range"].get<float>();
    float largest = 0.0f;  // the range is the page's largest value
    for (std::size_t i = 0; i < n; ++i) largest = std::max({largest, exr.r[i], exr.g[i], exr.b[i]});
    EXPECT_NEAR(range, largest, largest * 1e-3f) << name;
    const std::vector<std::uint8_t> bytes = png_bytes(out / enc[name]["file"].get<std::string>());
    ASSERT_EQ(bytes.size(), 4 * n);
    const std::vector<glm::vec3> d = encode::decode_rgbx(bytes, range, kind);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 e(exr.r[i], exr.g[i], exr.b[i]);
      const float top = std::max({e.r, e.g, e.b});
      const float a = bytes[4 * i + 3];
      const float half_step = kind == encode::Rgbx::rgbm ? range * a / (255.0f * 510.0f) : range / (510.0f * a);
      for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(d[i][k] - e[k]), half_step * 1.01f + 1e-3f * top) << name << i;
      if (top >= range / 255.0f) ++bright;
    }
    EXPECT_LT(enc[name]["error"]["median"].get<double>(), 0.01) << name;
  }
  EXPECT_GT(bright, n / 10);
  auto ktx = encode::read_ktx2(read_bytes(out / enc["ktx2"]["file"].get<std::string>()));
  ASSERT_TRUE(ktx) << ktx.error().message;
  EXPECT_EQ(ktx->format, encode::Ktx2Format::rgba16f);
  ASSERT_EQ(ktx->levels[0].width, exr.w);
  EXPECT_EQ(int(ktx->levels.size()), enc["ktx2"]["levels"].get<int>());
  EXPECT_GT(ktx->levels.size(), 5u);
  for (std::size_t i = 0; i < n; ++i) {  // both are half floats of the same values
    ASSERT_EQ(ktx->levels[0].texels[i].g, exr.g[i]) << i;
  }
  EXPECT_LE(enc["ktx2"]["error"]["max"].get<double>(), 1.0 / 2048.0);  // half's rounding of the baked values
}

TEST(CliEncodings, SceneGlbNamesItsLightmapsAndEmbedsThem) {
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  auto r = test::run_kiln("bake " + kBox + " -o '" + out.string() +
                          "' --samples 16 --format rgbm,ktx2 --ktx2-format e5b9g9r9 --embed");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json g = glb_json(out / "scene.glb");
  std::size_t named = 0;
  for (const json& mesh : g["meshes"])
    for (const json& prim : mesh["primitives"]) {
      if (!prim.contains("extras") || !prim["extras"]["kiln"].contains("page")) continue;
      const json& lm = prim["extras"]["kiln"]["lightmap"];
      EXPECT_EQ(lm["file"], "lightmap-0-rgbm.png");
      EXPECT_EQ(lm["encoding"], "rgbm");
      EXPECT_EQ(lm["texCoord"], 1);
      EXPECT_GT(lm["range"].get<double>(), 0.0);
      EXPECT_EQ(lm["files"]["ktx2"], "lightmap-0.ktx2");
      EXPECT_TRUE(fs::exists(out / lm["file"].get<std::string>()));
      // The embedded PNG is a texture whose image is the same file's bytes.
      const json& image = g["images"][g["textures"][lm["texture"].get<int>()]["source"].get<int>()];
      EXPECT_EQ(image["mimeType"], "image/png");
      EXPECT_EQ(g["bufferViews"][image["bufferView"].get<int>()]["byteLength"].get<std::size_t>(),
                fs::file_size(out / "lightmap-0-rgbm.png"));
      ++named;
    }
  EXPECT_GT(named, 3u);
  auto ktx = encode::read_ktx2(read_bytes(out / "lightmap-0.ktx2"));
  ASSERT_TRUE(ktx) << ktx.error().message;
  EXPECT_EQ(ktx->format, encode::Ktx2Format::e5b9g9r9);
  EXPECT_EQ(ktx->levels.size(), 1u);
}

// Khronos's glTF validator (installed by scripts/install-deps.sh with npm) finds no error and no warning
// in a scene.glb that names and embeds its lightmaps.
TEST(CliEncodings, SceneGlbWithEmbeddedLightmapsPassesTheGltfValidator) {
  const fs::path validator = test::source_dir() / ".test-tools/node_modules/gltf-validator";
  if (!fs::exists(validator / "package.json") || std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "the glTF validator is not installed (scripts/install-deps.sh installs it with npm)";
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  auto r = test::run_kiln("bake " + kBox + " -o '" + out.string() + "' --samples 16 --format rgbd,ktx2 --embed");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path report = dir.path() / "report.json";
  const std::string cmd = "node '" + (test::source_dir() / "tests/cli/validate_gltf.js").string() + "' '" +
                          validator.string() + "' '" + (out / "scene.glb").string() + "' > '" + report.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const json issues = json::parse(test::read_text(report));
  EXPECT_EQ(issues["numErrors"], 0) << issues.dump(1);
  EXPECT_EQ(issues["numWarnings"], 0) << issues.dump(1);
}

TEST(CliDirectional, WritesTheDirectionalLayersAndRefusesThePathTracer) {
  test::TempDir dir;
  for (const char* mode : {"sh", "dominant"}) {
    const auto out = dir.path() / mode;
    auto r = test::run_kiln("bake " + kBox + " -o '" + out.string() + "' --samples 16 --directional " + mode);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto names = test::exr_channels(out / "lightmap-0.exr");
    const std::vector<std::string> want =
        std::string(mode) == "sh" ? std::vector<std::string>{"shR.X", "shG.Y", "shB.Z"}
                                  : std::vector<std::string>{"dominant.X", "dominant.Y", "dominant.Z"};
    for (const auto& c : want) EXPECT_NE(std::find(names.begin(), names.end(), c), names.end()) << c;
    int w = 0, h = 0;
    const std::vector<float> y = test::read_exr_channel(out / "lightmap-0.exr", want[1].c_str(), w, h);
    for (float v : y) ASSERT_TRUE(v >= -1.0f && v <= 1.0f) << v;  // a direction times a directionality
    const json j = json::parse(test::read_text(out / "bake.json"));
    EXPECT_EQ(j["settings"]["directional"], mode);
  }
  auto r = test::run_kiln("bake " + kBox + " -o '" + (dir.path() / "p").string() +
                          "' --directional sh --indirect path");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--directional"), std::string::npos) << r.err;
  r = test::run_kiln("bake " + kBox + " -o '" + (dir.path() / "q").string() + "' --directional sh9");
  EXPECT_EQ(r.exit_code, 2);
}

// examples/mixed-light: the lamp (extras.kiln.mixed) and, from a config, the --sun light as mixed lights:
// bake.json lists them with their channels and parameters, the EXR carries the shadowmask layers, an 8-bit
// PNG holds the same, and scene.glb names it. A name that is no light of the scene is a usage error.
TEST(CliMixed, ShadowmaskLayersFilesAndManifest) {
  test::TempDir dir;
  const auto out = dir.path() / "out", config = dir.path() / "mixed.json";
  { std::ofstream(config) << R"({"mixed": "sun", "sun": [0.5, -1, 0.6, 3], "sun_angle": 3})"; }
  const std::string scene = "'" + (test::source_dir() / "examples/mixed-light/mixed-light.gltf").string() + "'";
  auto r = test::run_kiln("bake " + scene + " -o '" + out.string() + "' --texel-density 8 --samples 16 --config '" +
                          config.string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(test::read_text(out / "bake.json"));
  ASSERT_EQ(j["mixed_lights"].size(), 2u);
  EXPECT_EQ(j["mixed_lights"][0]["name"], "lamp");
  EXPECT_EQ(j["mixed_lights"][0]["type"], "point");
  EXPECT_EQ(j["mixed_lights"][0]["position"].size(), 3u);
  EXPECT_EQ(j["mixed_lights"][1]["name"], "sun");
  EXPECT_EQ(j["mixed_lights"][1]["type"], "directional");
  EXPECT_EQ(j["mixed_lights"][1]["angle_degrees"], 3.0);
  EXPECT_NE(j["mixed_lights"][0]["channel"], j["mixed_lights"][1]["channel"]);
  EXPECT_EQ(j["settings"]["mixed"], "sun");
  const json layers = j["layers"];
  EXPECT_NE(std::find(layers.begin(), layers.end(), "shadowmask"), layers.end());
  const fs::path exr = out / "lightmap-0.exr";
  int w = 0, h = 0;
  std::vector<std::vector<float>> mask;
  for (const char* c : {"shadowmask.R", "shadowmask.G", "shadowmask.B", "shadowmask.A"})
    mask.push_back(test::read_exr_channel(exr, c, w, h));
  const std::vector<float> state = test::read_exr_channel(exr, "state.Y", w, h);
  ASSERT_EQ(j["pages"][0]["shadowmask"], "shadowmask-0.png");
  const std::vector<std::uint8_t> png_bytes = read_bytes(out / "shadowmask-0.png");
  // Unassociated: channel A is a light's mask, not a coverage to multiply R, G, B by.
  auto png = image_io::read_memory(png_bytes.data(), png_bytes.size(), "shadowmask-0.png", true);
  ASSERT_TRUE(png) << png.error().message;
  ASSERT_EQ(png->channels, 4);
  ASSERT_EQ(png->width, w);
  int shadowed = 0, lit = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (state[i] != 1.0f) continue;
    for (int c = 0; c < 4; ++c) {
      const float v = mask[std::size_t(c)][i];
      ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << v;
      EXPECT_NEAR(png->pixels[4 * i + std::size_t(c)], v, 0.5f / 255.0f + 1e-3f);  // 8 bits, from the half
    }
    const float sun = mask[std::size_t(j["mixed_lights"][1]["channel"].get<int>())][i];
    shadowed += sun < 0.05f;
    lit += sun > 0.95f;
  }
  EXPECT_GT(shadowed, 5);  // the box's shadow
  EXPECT_GT(lit, 100);
  const json g = glb_json(out / "scene.glb");
  bool named = false;
  for (const auto& m : g["meshes"])
    for (const auto& p : m["primitives"]) named = named || p["extras"]["kiln"]["lightmap"].value("shadowmask", "") == "shadowmask-0.png";
  EXPECT_TRUE(named);

  const auto bad = dir.path() / "bad";
  r = test::run_kiln("bake " + scene + " -o '" + bad.string() + "' --mixed moon --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'moon'"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(bad));
}

TEST(CliEncodings, AnUnknownEncodingIsAUsageErrorAndWritesNothing) {
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  auto r = test::run_kiln("bake " + kBox + " -o '" + out.string() + "' --format rgbm,png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("format"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("png"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out / "bake.json"));
  r = test::run_kiln("bake " + kBox + " -o '" + out.string() + "' --ktx2-format bc6h");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace kiln
