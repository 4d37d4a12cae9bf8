// The options tables of `kiln atlas` and `kiln bake`, bake configs, and the library options they give.
#include "kiln/output/bake_settings.h"

#include <charconv>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace kiln::output {

namespace {

using json = nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

Result<glm::vec3> vec3_of(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    return Error{ErrorCode::bad_input, where + " must be an array of 3 numbers"};
  return glm::vec3(j[0].get<float>(), j[1].get<float>(), j[2].get<float>());
}

Result<bake::AreaLightType> area_light_type(const std::string& type, const std::string& where) {
  for (auto t : {bake::AreaLightType::sphere, bake::AreaLightType::rectangle, bake::AreaLightType::disk,
                 bake::AreaLightType::tube})
    if (bake::to_string(t) == type) return t;
  return Error{ErrorCode::bad_input, where + ": type must be sphere, rectangle, disk or tube"};
}

Result<bake::AreaLight> area_light_of(const json& j, const std::string& where) {
  if (!j.is_object()) return Error{ErrorCode::bad_input, where + " must be an object"};
  bake::AreaLight l;
  auto type = area_light_type(j.value("type", std::string()), where);
  if (!type) return type.error();
  l.type = *type;
  l.name = j.value("name", std::string(bake::to_string(l.type)));
  for (const auto& [key, value] : j.items()) {
    const std::string at = where + "." + key;
    auto vec = [&](glm::vec3& out) -> Result<void> {
      auto v = vec3_of(value, at);
      if (!v) return v.error();
      out = *v;
      return {};
    };
    Result<void> ok;
    if (key == "type" || key == "name")
      continue;
    else if (key == "radiance")
      ok = vec(l.radiance);
    else if (key == "position")
      ok = vec(l.position);
    else if (key == "end")
      ok = vec(l.end);
    else if (key == "normal")
      ok = vec(l.normal);
    else if (key == "edge_u")
      ok = vec(l.edge_u);
    else if (key == "edge_v")
      ok = vec(l.edge_v);
    else if (key == "radius" && value.is_number())
      l.radius = value.get<float>();
    else if (key == "two_sided" && value.is_boolean())
      l.two_sided = value.get<bool>();
    else
      return Error{ErrorCode::bad_input, at + ": unknown key or wrong type"};
    if (!ok) return ok.error();
  }
  if (l.type == bake::AreaLightType::disk && glm::length(l.normal) > 0) l.normal = glm::normalize(l.normal);
  return l;
}

json area_light_json(const bake::AreaLight& l) {
  auto v = [](const glm::vec3& x) { return json{x.x, x.y, x.z}; };
  return {{"type", bake::to_string(l.type)}, {"name", l.name},        {"radiance", v(l.radiance)},
          {"position", v(l.position)},       {"end", v(l.end)},       {"normal", v(l.normal)},
          {"edge_u", v(l.edge_u)},           {"edge_v", v(l.edge_v)}, {"radius", l.radius},
          {"two_sided", l.two_sided}};
}

}  // namespace

Settings atlas_settings(AtlasSettings& s) {
  return {
      option("texel-density", "texel_density", &s.texel_density,
             "Texels per metre (times each node's extras.kiln.scale)")
          .above_zero(),
      option("resolution", "resolution", &s.resolution,
             "Fit everything on one N x N page at the largest texel density that fits")
          .in(16, 16384)
          .off_at_zero(),
      option("padding", "padding", &s.padding, "Empty texels between any two charts").in(0, 64),
      option("packer", "packer", &s.packer, "kdtree (rectangles, fast) or horizon (chart profiles)")
          .one_of({"kdtree", "horizon"}),
      option("max-size", "max_size", &s.max_size, "Largest page side in texels; more pages open beyond it")
          .in(16, 16384),
      option("pack-retries", "pack_retries", &s.pack_retries,
             "With --resolution: repackings per order when refining the density (0: no refinement)")
          .in(0, 64),
      option("hard-angle", "hard_angle_degrees", &s.hard_angle,
             "Dihedral angle (degrees) above which an edge cuts charts")
          .in(1, 180),
      option("max-chart-area", "max_chart_area", &s.max_chart_area, "Largest chart surface in m² (0: unlimited)")
          .in(0, kInf),
      option("max-chart-size", "max_chart_size", &s.max_chart_size, "Largest chart extent in metres (0: unlimited)")
          .in(0, kInf),
  };
}

atlas::AtlasOptions atlas_options(const AtlasSettings& s, ProgressFn progress) {
  atlas::AtlasOptions o;
  o.texel_density = s.texel_density;
  o.resolution = s.resolution;
  o.padding = s.padding;
  o.max_size = s.max_size;
  o.pack_retries = s.pack_retries;
  o.packer = s.packer == "horizon" ? atlas::Packer::horizon : atlas::Packer::kdtree;
  o.hard_angle_degrees = s.hard_angle;
  o.max_chart_area = s.max_chart_area;
  o.max_chart_size = s.max_chart_size;
  o.progress = std::move(progress);
  return o;
}

Settings bake_settings(BakeSettings& s) {
  Settings t = atlas_settings(s.atlas);
  const Settings bake = {
      option("quality", "", &s.quality,
             "Preset of --samples, --min-samples and --noise (preview: 16, 8, 0.05; default: 24, 16, 0.02; "
             "production: 512, 32, 0.01); options given beside it win")
          .one_of({"preview", "default", "production"}),
      option("indirect", "indirect", &s.indirect,
             "cache: bounce passes that end their rays at the previous pass's lightmap; path: every sample traced "
             "to its end (the reference)")
          .one_of({"cache", "path"}),
      option("samples", "samples", &s.samples,
             "Most hemisphere samples per texel and pass (path: exactly this many paths per texel)")
          .in(1, 1 << 20),
      option("min-samples", "min_samples", &s.min_samples, "Fewest hemisphere samples per texel and pass (cache)")
          .in(1, 1 << 20),
      option("noise", "noise", &s.noise,
             "A texel stops sampling once the relative standard error of its E is under this (cache)")
          .in(0.001, 0.5),
      option("bounces", "bounces", &s.bounces,
             "Diffuse inter-reflections after the direct light (0: direct only; auto: until a pass adds under 2% of "
             "the light, the rest extrapolated)")
          .word_or_whole("auto", 0, 64),
      option("texel-samples", "texel_samples", &s.texel_samples,
             "Surface points per texel (the paths are spread over them)")
          .in(1, 64),
      option("env", "env", &s.env, "Equirectangular environment map (.hdr or .exr), importance sampled").path(),
      option("env-intensity", "environment_intensity", &s.env_intensity, "Multiplier of the environment map")
          .in(0, kInf),
      option("env-rotation", "environment_rotation_degrees", &s.env_rotation,
             "Turn of the environment about +Y, in degrees"),
      option("sky", "sky", &s.sky, "Constant sky radiance R,G,B (without --env)").numbers(3, 0),
      option("sun", "sun", &s.sun, "Add a sun: the direction its light travels X,Y,Z and its illuminance E").numbers(4),
      option("sun-angle", "sun_angle_degrees", &s.sun_angle,
             "Angular diameter of directional lights in degrees (soft shadows; the sun is 0.53)")
          .in(0, 89),
      option("ao-distance", "ao_distance", &s.ao_distance, "Bake the ao.Y layer: occlusion within this many metres")
          .in(0, kInf),
      option("ao-falloff", "ao_falloff", &s.ao_falloff,
             "AO weight (d / distance)^k for hits within the distance (0: binary)")
          .in(0, kInf),
      option("validity-rays", "validity_rays", &s.validity_rays,
             "Rays per surface point for the inside-geometry test (cache: the direct pass's first rays; 0: off)")
          .in(0, 4096),
      option("backface-fraction", "backface_fraction", &s.backface_fraction,
             "A point is inside geometry when more of its hits are back faces")
          .in(0, 1),
      option("no-denoise", "denoise", &s.no_denoise,
             "Do not filter the sky and bounce light (an edge-aware filter guided by normal, position and each "
             "texel's noise that never crosses a chart border or a texel that touches geometry)"),
      option("no-seams", "stitch_seams", &s.no_seams, "Do not stitch chart seams"),
      option("no-dilate", "dilate", &s.no_dilate, "Do not dilate into invalid and padding texels"),
      option("preview", "preview", &s.preview, "Also write preview-<page>.png, a tone-mapped picture of each page"),
      option("directional", "directional", &s.directional,
             "Directional lightmaps: sh (each channel's light direction and directionality), dominant (the "
             "luminance's), or none; needs --indirect cache")
          .one_of({"none", "sh", "dominant"}),
      option("mixed", "mixed_lights", &s.mixed,
             "Mixed lights, comma-separated names (besides lights with extras.kiln.mixed): their direct light is "
             "left out of E for the runtime to add per pixel, their shadows go to a shadowmask (4 channels: "
             "lights that light a common texel take different ones); needs --indirect cache"),
      option("format", "", &s.format,
             "Lightmap encodings, comma-separated: exr (always written: kiln view reads its layers), rgbm, rgbd "
             "(8-bit PNG), ktx2; scene.glb names the first"),
      option("ktx2-format", "", &s.ktx2_format, "Texel format of the ktx2 pages").one_of({"rgba16f", "e5b9g9r9"}),
      option("mips", "", &s.mips, "Give the ktx2 pages every mip level"),
      option("embed", "", &s.embed, "Embed the first PNG or KTX2 encoding's pages in scene.glb"),
      option("probes", "probes", &s.probes,
             "Light probes beside the lightmaps (OUTDIR/probes/): NX,NY,NZ for a grid over the scene's bounds, a "
             "spacing in metres, or 'nodes' for the nodes with extras.kiln.probe / reflection_probe alone (always "
             "included)"),
      option("probe-size", "probe_size", &s.probe_size, "Face size of each captured probe cube").in(4, 512),
      option("probe-samples", "probe_samples", &s.probe_samples, "GGX samples per specular texel of the probes")
          .in(1, 1 << 16),
      option("depfile", "depfile", &s.depfile,
             "Write a depfile (Make syntax) naming the scene and every file it references, for build systems")
          .path(),
      option("debug-dir", "debug_dir", &s.debug_dir,
             "Also write every page after each stage (4-light, 5-denoise, 6-dilate, 7-seams) as float EXR with "
             "all its layers (E, direct, indirect, position, normal, state, chart) into this folder")
          .path(),
      option("seed", "seed", &s.seed, "Sampler seed: the same seed gives the same lightmaps"),
      option("threads", "threads", &s.threads, "Worker threads (0: all cores)").in(0, 1024),
  };
  t.insert(t.end(), bake.begin(), bake.end());
  return t;
}

std::span<const QualityPreset> quality_presets() {
  static constexpr QualityPreset kPresets[] = {
      {"preview", 16, 8, 0.05f}, {"default", 24, 16, 0.02f}, {"production", 512, 32, 0.01f}};
  return kPresets;
}

void apply_quality(BakeSettings& s, const std::function<bool(const std::string&)>& given) {
  for (const QualityPreset& q : quality_presets()) {
    if (q.name != s.quality) continue;
    if (!given("samples")) s.samples = q.samples;
    if (!given("min_samples")) s.min_samples = std::min(q.min_samples, s.samples);
    if (!given("noise")) s.noise = q.noise;
  }
}

Result<void> read_bake_config(const std::filesystem::path& path, BakeSettings& s,
                              const std::function<bool(const std::string&)>& skip, std::vector<std::string>* keys) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad_input(path.string(), "cannot read the bake config");
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad_input(path.string(), "not a JSON object");
  std::vector<bake::AreaLight> lights;
  auto unknown = [&](const std::string& key, const json& value) -> Result<void> {
    if (key != "area_lights") return bad_input(path.string(), "unknown setting \"" + key + "\"");
    if (!value.is_array()) return bad_input(path.string(), "\"area_lights\" must be an array");
    for (std::size_t i = 0; i < value.size(); ++i) {
      auto l = area_light_of(value[i], "area_lights[" + std::to_string(i) + "]");
      if (!l) return bad_input(path.string(), l.error().message);
      lights.push_back(*l);
    }
    return {};
  };
  auto record = [&](const std::string& key) {
    if (keys) keys->push_back(key);
    return skip(key);
  };
  if (auto r = from_json(bake_settings(s), j, path, record, unknown); !r) return r;
  s.area_lights.insert(s.area_lights.end(), lights.begin(), lights.end());
  return {};
}

json bake_settings_json(BakeSettings s) {
  json j = to_json(bake_settings(s));
  j["area_lights"] = json::array();
  for (const auto& l : s.area_lights) j["area_lights"].push_back(area_light_json(l));
  return j;
}

Result<bake::BakeOptions> bake_options(const BakeSettings& s, ProgressFn progress) {
  bake::BakeOptions o;
  if (!s.sky.empty() && s.sky.size() != 3) return Error{ErrorCode::usage, "sky takes three numbers R,G,B"};
  if (!s.sun.empty()) {
    const glm::vec3 d = s.sun.size() == 4 ? glm::vec3(s.sun[0], s.sun[1], s.sun[2]) : glm::vec3(0.0f);
    if (!(glm::length(d) > 0.0f) || !(s.sun[3] >= 0.0f))
      return Error{ErrorCode::usage, "sun takes a direction X,Y,Z (not zero) and an illuminance E >= 0"};
    scene::Light sun;
    sun.name = "sun";
    sun.type = scene::LightType::directional;
    sun.direction = glm::normalize(d);
    sun.intensity = s.sun[3];
    o.punctual_lights.push_back(sun);
  }
  if (s.min_samples > s.samples) return Error{ErrorCode::usage, "min_samples must be at most samples"};
  o.indirect = s.indirect == "path" ? bake::Indirect::path : bake::Indirect::cache;
  o.directional = s.directional == "sh"         ? bake::Directional::sh
                  : s.directional == "dominant" ? bake::Directional::dominant
                                                : bake::Directional::none;
  std::stringstream names(s.mixed);
  for (std::string name; std::getline(names, name, ',');)
    if (!name.empty()) o.mixed_lights.push_back(name);
  o.samples = s.samples;
  o.min_samples = s.min_samples;
  o.noise = s.noise;
  o.bounces = bake::kAutoBounces;
  if (s.bounces != "auto") {
    const char* end = s.bounces.data() + s.bounces.size();
    const auto [at, ec] = std::from_chars(s.bounces.data(), end, o.bounces);
    if (ec != std::errc() || at != end) return Error{ErrorCode::usage, "bounces must be auto or a whole number"};
  }
  o.texel_samples = s.texel_samples;
  o.seed = s.seed;
  o.threads = s.threads;
  o.validity_rays = s.validity_rays;
  o.backface_fraction = s.backface_fraction;
  o.ao_distance = s.ao_distance;
  o.ao_falloff = s.ao_falloff;
  o.sun_angle_degrees = s.sun_angle;
  if (s.sky.size() == 3) o.sky = {s.sky[0], s.sky[1], s.sky[2]};
  o.environment_intensity = s.env_intensity;
  o.environment_rotation_degrees = s.env_rotation;
  o.denoise = !s.no_denoise;
  o.dilate = !s.no_dilate;
  o.stitch_seams = !s.no_seams;
  o.hard_angle_degrees = s.atlas.hard_angle;
  o.area_lights = s.area_lights;
  o.progress = std::move(progress);
  return o;
}

}  // namespace kiln::output
