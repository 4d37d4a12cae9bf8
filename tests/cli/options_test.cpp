// The options tables: every option of `kiln bake` is taken from a bake config and recorded in bake.json,
// whose settings give the same settings back as a config; range errors read alike from the command line
// and from a config; library errors name options; docs/cli.md shows the tables kiln prints.
#include <fstream>

#include <nlohmann/json.hpp>

#include "exr_util.h"
#include "kiln/core/exr.h"
#include "kiln/output/bake_directory.h"
#include "kiln/output/bake_settings.h"
#include "test_util.h"

namespace kiln {
namespace {

using json = nlohmann::json;
using test::run_kiln;

std::string q(const std::filesystem::path& p) {
  std::string quoted = "'";
  quoted += p.string();
  quoted += "'";
  return quoted;
}
const std::string kBox = q(test::source_dir() / "examples/cornell-box/cornell-box.gltf");

void write_sky_exr(const std::filesystem::path& path) {
  exr::Image image;
  image.width = 16;
  image.height = 8;
  for (const char* c : {"R", "G", "B"}) image.channels.push_back({c, std::vector<float>(16 * 8, 0.5f)});
  auto written = exr::write(path, image, exr::PixelType::float32, exr::Compression::none);
  ASSERT_TRUE(written) << written.error().message;
}

// A value other than the default for every setting of kiln bake, cheap to bake with.
json every_setting() {
  return {{"texel_density", 10.0},
          {"resolution", 64},
          {"padding", 1},
          {"packer", "horizon"},
          {"max_size", 512},
          {"pack_retries", 1},
          {"hard_angle", 50.0},
          {"max_chart_area", 100.0},
          {"max_chart_size", 100.0},
          {"quality", "preview"},
          {"indirect", "path"},
          {"samples", 4},
          {"min_samples", 2},
          {"noise", 0.1},
          {"bounces", 1},
          {"texel_samples", 2},
          {"env", "sky.exr"},
          {"env_intensity", 0.5},
          {"env_rotation", 10.0},
          {"sky", {0.1, 0.2, 0.3}},
          {"sun", {-0.3, -0.9, -0.3, 2.0}},
          {"sun_angle", 1.0},
          {"ao_distance", 0.2},
          {"ao_falloff", 1.0},
          {"validity_rays", 6},
          {"backface_fraction", 0.4},
          {"no_denoise", true},
          {"no_seams", true},
          {"no_dilate", true},
          {"preview", true},
          {"format", "rgbd,exr"},
          {"ktx2_format", "e5b9g9r9"},
          {"mips", true},
          {"embed", true},
          {"probes", "1,1,1"},
          {"probe_size", 8},
          {"probe_samples", 8},
          {"depfile", "deps.d"},
          {"debug_dir", "debug"},
          {"seed", 7},
          {"threads", 1}};
}

TEST(CliOptions, EveryBakeOptionComesFromTheConfigAndGoesToTheManifest) {
  test::TempDir dir;
  write_sky_exr(dir.path() / "sky.exr");
  json config = every_setting();
  output::BakeSettings defaults;
  const json default_json = output::to_json(output::bake_settings(defaults));
  for (const auto& row : output::bake_settings(defaults)) {
    // --directional and --mixed need the cache, and the config sets the path tracer: CliDirectional and
    // CliMixed read them back.
    if (row.key() == "directional" || row.key() == "mixed") continue;
    ASSERT_TRUE(config.contains(row.key())) << "the test gives no value for --" << row.name;
    EXPECT_NE(config[row.key()], default_json[row.key()]) << row.key() << " is given its default";
  }
  EXPECT_EQ(config.size() + 2, default_json.size());
  config["area_lights"] = {{{"type", "tube"},
                            {"name", "neon"},
                            {"radiance", {1, 2, 3}},
                            {"position", {0, 1, 0}},
                            {"end", {0.5, 1, 0}},
                            {"radius", 0.02}}};
  { std::ofstream(dir.path() / "bake.json") << config.dump(2); }

  const auto out = dir.path() / "out";
  auto r = run_kiln("bake -q " + kBox + " -o " + q(out) + " --config " + q(dir.path() / "bake.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json settings = json::parse(test::read_text(out / "bake.json"))["settings"];
  const json expected = every_setting();
  for (const auto& [key, value] : expected.items()) {
    if (key == "env" || key == "depfile" || key == "debug_dir") {
      EXPECT_EQ(settings[key], (dir.path() / value.get<std::string>()).string()) << key;
    } else if (value.is_number_float()) {
      EXPECT_NEAR(settings[key].get<double>(), value.get<double>(), 1e-6) << key;
    } else if (value.is_array()) {
      ASSERT_EQ(settings[key].size(), value.size()) << key;
      for (std::size_t i = 0; i < value.size(); ++i)
        EXPECT_NEAR(settings[key][i].get<double>(), value[i].get<double>(), 1e-6) << key;
    } else {
      EXPECT_EQ(settings[key], value) << key;
    }
  }
  ASSERT_EQ(settings["area_lights"].size(), 1u);
  const json& tube = settings["area_lights"][0];
  EXPECT_EQ(tube["type"], "tube");
  EXPECT_NEAR(tube["end"][0].get<double>(), 0.5, 1e-6);
  for (const char* key : {"normal", "edge_u", "edge_v", "two_sided"}) EXPECT_TRUE(tube.contains(key)) << key;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "deps.d"));
  for (const char* stage : {"4-light"})  // the config turns denoising, dilation and seams off
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "debug" / (std::string(stage) + "-0.exr"))) << stage;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "debug/6-dilate-0.exr"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "debug/5-denoise-0.exr"));
  EXPECT_TRUE(std::filesystem::exists(out / "probes/probes.json"));

  // bake.json's settings are a config that gives the same settings back.
  { std::ofstream(dir.path() / "again.json") << settings.dump(2); }
  output::BakeSettings again;
  auto read = output::read_bake_config(dir.path() / "again.json", again, [](const std::string&) { return false; });
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(output::bake_settings_json(again), settings);
}

TEST(CliOptions, RangeErrorsReadAlikeOnTheCommandLineAndInAConfig) {
  test::TempDir dir;
  auto cli = run_kiln("bake " + kBox + " -o " + q(dir.path() / "a") + " --padding 70");
  EXPECT_EQ(cli.exit_code, 2);
  EXPECT_NE(cli.err.find("must be between 0 and 64 (got 70)"), std::string::npos) << cli.err;
  { std::ofstream(dir.path() / "bad.json") << R"({"padding": 70})"; }
  auto config = run_kiln("bake " + kBox + " -o " + q(dir.path() / "b") + " --config " + q(dir.path() / "bad.json"));
  EXPECT_EQ(config.exit_code, 3);
  EXPECT_NE(config.err.find("bad.json: \"padding\" must be between 0 and 64 (got 70)"), std::string::npos)
      << config.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "b/bake.json"));
}

TEST(CliOptions, LibraryErrorsAreToldInOptionNames) {
  output::AtlasSettings defaults;
  const auto table = output::atlas_settings(defaults);
  EXPECT_EQ(output::with_option_names("texel_density must be > 0; raise max_size (max_size_x stays)", table),
            "--texel-density must be > 0; raise --max-size (max_size_x stays)");
  EXPECT_EQ(output::with_option_names("hard_angle_degrees must be between 1 and 180", table),
            "--hard-angle must be between 1 and 180");
  // A library caller gets the library's words.
  output::BakeRequest request;
  request.scene = test::source_dir() / "examples/cornell-box/cornell-box.gltf";
  request.settings.atlas.padding = 99;
  auto r = output::bake_directory(request);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::usage);
  EXPECT_EQ(r.error().message, "padding must be between 0 and 64 (got 99)");
}

// docs/cli.md carries `kiln --help-markdown` between its two markers.
TEST(CliOptions, DocsShowTheOptionTables) {
  auto r = run_kiln("--help-markdown");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string doc = test::read_text(test::source_dir() / "docs/cli.md");
  const std::string begin = "<!-- options: generated by `kiln --help-markdown` -->\n", end = "<!-- options: end -->";
  const auto a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), r.out + "\n")
      << "docs/cli.md is out of date: paste `build/cli/kiln --help-markdown` between the markers";
}

}  // namespace
}  // namespace kiln
