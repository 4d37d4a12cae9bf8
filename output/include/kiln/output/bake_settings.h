// kiln/output/bake_settings.h — the settings of `kiln atlas` and `kiln bake` as plain values, their options
// tables, bake configs, and the library options they turn into.
//
// Defaults come from the library structs (AtlasOptions, BakeOptions), so the command line, configs and the
// library cannot disagree on them.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/bake/bake.h"
#include "kiln/output/settings.h"

namespace kiln::output {

struct AtlasSettings {
  float texel_density = atlas::AtlasOptions{}.texel_density;
  int resolution = atlas::AtlasOptions{}.resolution;
  int padding = atlas::AtlasOptions{}.padding;
  int max_size = atlas::AtlasOptions{}.max_size;
  int pack_retries = atlas::AtlasOptions{}.pack_retries;
  std::string packer = std::string(atlas::to_string(atlas::AtlasOptions{}.packer));
  float hard_angle = atlas::AtlasOptions{}.hard_angle_degrees;
  float max_chart_area = atlas::AtlasOptions{}.max_chart_area;
  float max_chart_size = atlas::AtlasOptions{}.max_chart_size;
};

// The atlas rows, shared by `kiln atlas` and `kiln bake`.
Settings atlas_settings(AtlasSettings& s);
atlas::AtlasOptions atlas_options(const AtlasSettings& s, ProgressFn progress);

struct BakeSettings {
  AtlasSettings atlas;
  std::string quality = "default";  // preview | default | production: samples, min_samples and noise
  std::string indirect = std::string(bake::to_string(bake::BakeOptions{}.indirect));
  int samples = bake::BakeOptions{}.samples;
  int min_samples = bake::BakeOptions{}.min_samples;
  float noise = bake::BakeOptions{}.noise;
  std::string bounces = "auto";  // or a whole number
  int texel_samples = bake::BakeOptions{}.texel_samples;
  std::uint32_t seed = bake::BakeOptions{}.seed;
  int threads = bake::BakeOptions{}.threads;
  std::string env;  // equirectangular map; empty: the sky
  float env_intensity = bake::BakeOptions{}.environment_intensity;
  float env_rotation = bake::BakeOptions{}.environment_rotation_degrees;
  std::vector<float> sky;  // R,G,B; empty: black
  std::vector<float> sun;  // travel direction X,Y,Z and illuminance E; empty: no sun
  float sun_angle = bake::BakeOptions{}.sun_angle_degrees;
  float ao_distance = bake::BakeOptions{}.ao_distance;
  float ao_falloff = bake::BakeOptions{}.ao_falloff;
  int validity_rays = bake::BakeOptions{}.validity_rays;
  float backface_fraction = bake::BakeOptions{}.backface_fraction;
  bool no_denoise = !bake::BakeOptions{}.denoise;
  bool no_seams = !bake::BakeOptions{}.stitch_seams;
  bool no_dilate = !bake::BakeOptions{}.dilate;
  bool preview = false;                      // preview-<page>.png beside each lightmap
  std::string directional = std::string(bake::to_string(bake::BakeOptions{}.directional));
  std::string mixed;                         // comma-separated names of lights to bake as mixed (shadowmask)
  std::string format = "exr";                // comma-separated: exr, rgbm, rgbd, ktx2 (lightmap_files.h)
  std::string ktx2_format = "rgba16f";       // or e5b9g9r9
  bool mips = false;                         // KTX2 pages with every mip level
  bool embed = false;                        // PNG and KTX2 pages inside scene.glb
  std::string probes;                        // "NX,NY,NZ", a spacing in metres, or "nodes"; empty: the probe nodes only
  int probe_size = 32;                       // face size of each captured cube
  int probe_samples = 256;                   // GGX samples per specular texel of the captured probes
  std::string depfile;                       // a Makefile-syntax depfile of bake.json's inputs; empty: none
  std::string debug_dir;                     // each stage's pages as EXR (<stage>-<page>.exr); empty: none
  std::vector<bake::AreaLight> area_lights;  // from a config's "area_lights"
};

Settings bake_settings(BakeSettings& s);

// A quality preset: what `--quality NAME` sets.
struct QualityPreset {
  std::string_view name;
  int samples, min_samples;
  float noise;
};
std::span<const QualityPreset> quality_presets();

// Sets samples, min_samples and noise from s.quality where `given` says the key was not given (on the
// command line or in a config).
void apply_quality(BakeSettings& s, const std::function<bool(const std::string& key)>& given);

// Reads a bake config (a JSON object of settings by key, and "area_lights") into `s`, leaving the keys
// `skip` returns true for (those given on the command line); the keys of settings it holds go to `keys`.
// Errors name the file (ErrorCode::bad_input).
Result<void> read_bake_config(const std::filesystem::path& file, BakeSettings& s,
                              const std::function<bool(const std::string& key)>& skip,
                              std::vector<std::string>* keys = nullptr);

// Every setting by key, area lights included: what bake.json records, and a config that gives it back.
nlohmann::json bake_settings_json(BakeSettings s);

// The library options of the settings (lights from --sun and the area lights; no environment map, which
// the caller loads from `env`). Errors name the settings' keys (ErrorCode::usage).
Result<bake::BakeOptions> bake_options(const BakeSettings& s, ProgressFn progress);

}  // namespace kiln::output
