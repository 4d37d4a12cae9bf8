// `kiln bake`: the files of docs/formats.md, determinism across thread counts, bad input, the
// bake config, and Ctrl-C leaving no output that looks complete.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "exr_util.h"
#include "test_util.h"

namespace kiln {
namespace {

using test::run_kiln;

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
const std::string kBox = "'" + (test::source_dir() / "examples/cornell-box/cornell-box.gltf").string() + "'";

bool no_staging_left(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind(".kiln-partial", 0) == 0 ||
        e.path().filename().string().rfind(".tmp-", 0) == 0)
      return false;
  return true;
}

TEST(CliBake, WritesSceneLightmapsAndManifest) {
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  auto r = run_kiln("bake " + kBox + " -o " + q(out) + " --samples 32 --ao-distance 0.3 --preview");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(no_staging_left(out));
  auto j = nlohmann::json::parse(test::read_text(out / "bake.json"));
  EXPECT_EQ(j["tool"]["name"], "kiln");
  EXPECT_EQ(j["input"]["hash"].get<std::string>().size(), std::string("fnv1a64:").size() + 16);
  EXPECT_EQ(j["settings"]["samples"], 32);
  EXPECT_EQ(j["scene"], "scene.glb");
  for (const char* key : {"seconds", "rays", "rays_per_second", "stages", "texels", "invalid_texels"})
    EXPECT_TRUE(j["stats"].contains(key)) << key;
  EXPECT_GT(j["stats"]["rays"].get<double>(), 1e5);
  EXPECT_GT(j["stats"]["rays_per_second"].get<double>(), 0.0);
  EXPECT_GT(j["stats"]["invalid_texels"].get<int>(), 0);  // floor texels under the two blocks
  EXPECT_EQ(j["atlas"]["overlaps"], 0);
  ASSERT_EQ(j["pages"].size(), 1u);
  const auto exr = out / j["pages"][0]["file"].get<std::string>();
  EXPECT_EQ(exr.filename(), "lightmap-0.exr");
  auto names = test::exr_channels(exr);
  for (const char* c :
       {"R", "G", "B", "direct.R", "direct.G", "direct.B", "indirect.R", "indirect.G", "indirect.B", "ao.Y"})
    EXPECT_NE(std::find(names.begin(), names.end(), c), names.end()) << c;
  test::expect_exr_layout(exr, exr::PixelType::half, exr::Compression::zip);
  int w = 0, h = 0;
  auto g = test::read_exr_channel(exr, "G", w, h);
  EXPECT_EQ(w, j["pages"][0]["width"].get<int>());
  double lit = 0;
  for (float v : g) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
    lit += v;
  }
  EXPECT_GT(lit, 0.0);
  EXPECT_TRUE(std::filesystem::file_size(out / "preview-0.png") > 100);
  EXPECT_EQ(run_kiln("info -q " + q(out / "scene.glb")).exit_code, 0);
}

TEST(CliBake, SameSeedGivesByteIdenticalLightmapsWithOneThreadOrTwo) {
  test::TempDir dir;
  auto a = run_kiln("bake -q " + kBox + " -o " + q(dir.path() / "a") + " --samples 16 --threads 1 --seed 3");
  auto b = run_kiln("bake -q " + kBox + " -o " + q(dir.path() / "b") + " --samples 16 --threads 2 --seed 3");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(test::read_text(dir.path() / "a/lightmap-0.exr"), test::read_text(dir.path() / "b/lightmap-0.exr"));
  EXPECT_EQ(test::read_text(dir.path() / "a/scene.glb"), test::read_text(dir.path() / "b/scene.glb"));
  auto c = run_kiln("bake -q " + kBox + " -o " + q(dir.path() / "c") + " --samples 16 --seed 4");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(test::read_text(dir.path() / "a/lightmap-0.exr"), test::read_text(dir.path() / "c/lightmap-0.exr"));
}

// Adaptive sampling stops each texel on its own noise: still the same bytes with 1 thread or 2.
TEST(CliBake, EveryPresetGivesTheSameBytesWithOneThreadOrTwo) {
  test::TempDir dir;
  for (const std::string preset : {"preview", "default", "production"}) {
    const std::string common = "bake -q " + kBox + " --texel-density 16 --quality " + preset + " -o ";
    auto a = run_kiln(common + q(dir.path() / (preset + "1")) + " --threads 1");
    auto b = run_kiln(common + q(dir.path() / (preset + "2")) + " --threads 2");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(test::read_text(dir.path() / (preset + "1/lightmap-0.exr")),
              test::read_text(dir.path() / (preset + "2/lightmap-0.exr")))
        << preset;
  }
}

TEST(CliBake, ConfigSettingsAndAreaLightsWithTheCommandLineWinning) {
  test::TempDir dir;
  const auto config = dir.path() / "bake.json";
  {
    std::ofstream f(config);
    f << R"({"samples": 8, "bounces": 1, "texel-density": 20,
             "area_lights": [{"type": "sphere", "position": [0.0, 1.0, 0.0], "radius": 0.1, "radiance": [10, 10, 10]}]})";
  }
  auto r = run_kiln("bake -q " + kBox + " -o " + q(dir.path() / "out") + " --config " + q(config) + " --bounces 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(dir.path() / "out/bake.json"));
  EXPECT_EQ(j["settings"]["samples"], 8);
  EXPECT_EQ(j["settings"]["bounces"], 0);
  EXPECT_EQ(j["settings"]["texel_density"], 20.0);
  ASSERT_EQ(j["settings"]["area_lights"].size(), 1u);
  EXPECT_EQ(j["settings"]["area_lights"][0]["type"], "sphere");
}

TEST(CliBake, BadInputIsExitCode3WithOneLineAndNoOutput) {
  test::TempDir dir;
  const auto out = dir.path() / "out";
  auto one_line = [](const test::RunResult& r) { return std::count(r.err.begin(), r.err.end(), '\n') == 1; };
  auto missing = run_kiln("bake " + q(dir.path() / "nope.gltf") + " -o " + q(out));
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_TRUE(one_line(missing)) << missing.err;
  auto env = run_kiln("bake " + kBox + " -o " + q(out) + " --env " + q(dir.path() / "nope.hdr"));
  EXPECT_EQ(env.exit_code, 3);
  EXPECT_NE(env.err.find("nope.hdr"), std::string::npos) << env.err;
  EXPECT_TRUE(one_line(env)) << env.err;
  const auto config = dir.path() / "bad.json";
  for (const char* text :
       {"{not json", R"({"samples": "many"})", R"({"sampels": 4})", R"({"area_lights": [{"type": "spot"}]})"}) {
    { std::ofstream(config) << text; }
    auto r = run_kiln("bake " + kBox + " -o " + q(out) + " --config " + q(config));
    EXPECT_EQ(r.exit_code, 3) << text;
    EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
    EXPECT_TRUE(one_line(r)) << r.err;
  }
  EXPECT_EQ(run_kiln("bake " + kBox + " -o " + q(out) + " --samples 0").exit_code, 2);
  EXPECT_EQ(run_kiln("bake " + kBox + " -o " + q(out) + " --sky 1,2").exit_code, 2);
  // The sampling options: a noise target in (0, 1), a minimum not above the maximum, a known preset.
  for (const char* bad : {"--noise 0", "--noise 1", "--noise -0.1", "--min-samples 100 --samples 10", "--quality best",
                          "--bounces many", "--bounces 65", "--indirect photons"}) {
    auto r = run_kiln("bake " + kBox + " -o " + q(out) + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(r.err.find(option), std::string::npos) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "a failed run left files behind";
}

TEST(CliBake, InterruptStopsCleanlyWithoutAManifest) {
  test::TempDir dir;
  const auto out = dir.path() / "out", status = dir.path() / "status", log = dir.path() / "log";
  // A bake that would take minutes, interrupted once it is tracing: once its progress shows a bake stage,
  // as kiln sets its SIGINT handler before any output. A script's background job starts with SIGINT
  // ignored, so a signal sent while kiln is still starting (its libraries load in ~0.4 s) would be lost.
  const std::string cmd = "'" + std::string(KILN_EXE) + "' bake " + kBox + " -o " + q(out) + " --samples 1000000 2>" +
                          q(log) + " & pid=$!; for i in $(seq 600); do grep -q 'bake: ' " + q(log) +
                          " && break; sleep 0.1; done; kill -INT $pid; wait $pid; echo $? > " + q(status);
  const auto script = dir.path() / "interrupt.sh";
  { std::ofstream(script) << cmd << "\n"; }
  ASSERT_EQ(std::system(("bash " + q(script)).c_str()), 0);
  EXPECT_EQ(test::read_text(status), "130\n");
  EXPECT_FALSE(std::filesystem::exists(out / "bake.json"));
  EXPECT_FALSE(std::filesystem::exists(out / "lightmap-0.exr"));
  if (std::filesystem::exists(out)) {
    EXPECT_TRUE(no_staging_left(out));
  }
}

}  // namespace
}  // namespace kiln

namespace kiln {
namespace {

TEST(CliBake, ProbesBesideTheLightmapsFromAGridAndTheSceneNodes) {
  test::TempDir dir;
  const auto out = dir.path() / "baked";
  const std::string room = q(test::source_dir() / "examples/pipeline/lit-room.gltf");
  auto r =
      run_kiln("bake -q " + room + " -o " + q(out) + " --samples 16 --probes 2,1,2 --probe-size 16 --probe-samples 64");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(out / "probes/probes.json"));
  ASSERT_EQ(j["probes"].size(), 6u);  // 4 on the grid, then the two probe nodes
  EXPECT_EQ(j["probes"][4]["name"], "probe_centre");
  EXPECT_EQ(j["probes"][5]["name"], "mirror_probe");
  EXPECT_TRUE(j["probes"][5]["reflection"].get<bool>());
  for (std::size_t i = 0; i < j["probes"].size(); ++i) {
    const auto& p = j["probes"][i];
    ASSERT_EQ(p["position"].size(), 3u);
    if (!p["valid"].get<bool>()) continue;
    ASSERT_EQ(p["sh"].size(), 9u);
    EXPECT_GT(p["sh"][0][1].get<double>(), 0.0) << i;  // the room is lit
    EXPECT_TRUE(std::filesystem::exists(out / "probes" / p["irradiance"].get<std::string>()));
    for (const auto& f : p["specular"]) EXPECT_TRUE(std::filesystem::exists(out / "probes" / f.get<std::string>()));
  }
  EXPECT_TRUE(std::filesystem::exists(out / "probes/dfg.exr"));
  auto manifest = nlohmann::json::parse(test::read_text(out / "bake.json"));
  EXPECT_EQ(manifest["probes"]["stats"]["probes"], 6);
  EXPECT_EQ(run_kiln("bake -q " + room + " -o " + q(out) + " --probes 2,x").exit_code, 2);
}

}  // namespace
}  // namespace kiln
