// `kiln probes --env`: the files of docs/formats.md "Probe files" for one distant environment, checked on a
// constant map (SH c00 = 2√π L, irradiance π L, every specular level L) and for bad input.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "exr_util.h"
#include "test_util.h"

namespace kiln {
namespace {

using test::run_kiln;
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

void write_constant_exr(const std::filesystem::path& path, int w, int h, float r, float g, float b) {
  exr::Image image;
  image.width = w;
  image.height = h;
  image.channels = {
      {"R", std::vector<float>(w * h, r)}, {"G", std::vector<float>(w * h, g)}, {"B", std::vector<float>(w * h, b)}};
  auto written = exr::write(path, image, exr::PixelType::float32, exr::Compression::none);
  ASSERT_TRUE(written) << written.error().message;
}

std::vector<float> read_green(const std::filesystem::path& path, int& w, int& h) {
  return test::read_exr_channel(path, "G", w, h);
}

TEST(CliProbes, ConstantEnvironmentGivesTheAnalyticFiles) {
  test::TempDir dir;
  const auto env = dir.path() / "white.exr", out = dir.path() / "probes";
  write_constant_exr(env, 64, 32, 0.5f, 1.0f, 2.0f);
  auto r = run_kiln("probes --env " + q(env) + " -o " + q(out) +
                    " --size 32 --samples 64 --irradiance-size 8 --dfg-size 32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(out / "probes.json"));
  ASSERT_EQ(j["probes"].size(), 1u);
  const auto& p = j["probes"][0];
  EXPECT_TRUE(p["valid"].get<bool>());
  ASSERT_EQ(p["sh"].size(), 9u);
  EXPECT_NEAR(p["sh"][0][1].get<double>(), 2.0 * std::sqrt(M_PI) * 1.0, 1e-3);  // c00 = 2√π L
  // Higher bands vanish up to the quadrature error of texel centres on a 64 × 32 map (< 0.1% of c00).
  for (int k = 1; k < 9; ++k) EXPECT_NEAR(p["sh"][k][1].get<double>(), 0.0, 1e-3 * 2.0 * std::sqrt(M_PI));
  EXPECT_GT(p["sh_ringing"].get<double>(), 0.0);  // nothing rings
  const int levels = j["specular"]["levels"];
  ASSERT_GE(levels, 2);
  for (int k = 0; k < levels; ++k) {
    int w, h;
    const auto g = read_green(out / ("specular-0-" + std::to_string(k) + ".exr"), w, h);
    EXPECT_EQ(w, std::max(1, 32 >> k));
    EXPECT_EQ(h, 6 * w);
    for (float v : g) ASSERT_NEAR(v, 1.0f, 2e-3f) << "level " << k;  // every level equals L
  }
  int w, h;
  const auto e = read_green(out / "irradiance-0.exr", w, h);
  EXPECT_EQ(w, 8);
  EXPECT_EQ(h, 48);
  for (float v : e) ASSERT_NEAR(v, M_PI, 4e-3);  // E = π L
  const auto dfg = read_green(out / "dfg.exr", w, h);
  EXPECT_EQ(w, 32);
  EXPECT_EQ(h, 32);
  test::expect_exr_layout(out / "irradiance-0.exr", exr::PixelType::half, exr::Compression::zip);
  test::expect_exr_layout(out / "specular-0-0.exr", exr::PixelType::half, exr::Compression::zip);
  test::expect_exr_layout(out / "dfg.exr", exr::PixelType::float32, exr::Compression::zip);
}

TEST(CliProbes, BadInputAndOptions) {
  test::TempDir dir;
  auto missing = run_kiln("probes --env " + q(dir.path() / "none.hdr") + " -o " + q(dir.path() / "out"));
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find("none.hdr"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  EXPECT_EQ(run_kiln("probes -o " + q(dir.path() / "out")).exit_code, 2);  // no --env
  const auto env = dir.path() / "white.exr";
  write_constant_exr(env, 16, 8, 1, 1, 1);
  EXPECT_EQ(
      run_kiln("probes --env " + q(env) + " -o " + q(dir.path() / "out") + " --irradiance-method wavelets").exit_code,
      2);
}

}  // namespace
}  // namespace kiln

namespace kiln {
namespace {

TEST(CliProbes, ProbesOfASceneOnAGridBySpacing) {
  test::TempDir dir;
  const auto out = dir.path() / "probes";
  const std::string room = "'" + (test::source_dir() / "examples/pipeline/lit-room.gltf").string() + "'";
  auto r = run_kiln("probes -q " + room + " --grid 1.5 -o '" + out.string() + "' --size 16 --samples 32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(out / "probes.json"));
  // The room is 4 × 2.5 × 4 m: 3 × 2 × 3 probes at 1.5 m, then its two probe nodes.
  EXPECT_EQ(j["grid"], nlohmann::json({3, 2, 3}));
  ASSERT_EQ(j["probes"].size(), 20u);
  EXPECT_TRUE(std::filesystem::exists(out / "dfg.exr"));
  EXPECT_TRUE(std::filesystem::exists(out / "irradiance-0.exr"));
  EXPECT_FALSE(std::filesystem::exists(out / "lightmap-0.exr"));  // only the probe files, directly in DIR
  for (const auto& e : std::filesystem::directory_iterator(out))
    EXPECT_NE(e.path().filename().string().rfind(".kiln", 0), 0u) << "left behind: " << e.path();
  EXPECT_EQ(run_kiln("probes " + room + " --env x.hdr -o '" + out.string() + "'").exit_code, 2);  // one or the other
}

}  // namespace
}  // namespace kiln
