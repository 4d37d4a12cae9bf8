// `kiln bake SCENE -o OUTDIR`: atlas, lightmaps, scene.glb and the bake.json manifest (DESIGN.md
// "Output files"). Options may also come from a bake config (--config); the command line wins.
#include <chrono>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "kiln/bake/bake.h"
#include "kiln/bake/probe_capture.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/core/log.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"
#include "kiln/scene/load.h"
#include "kiln/scene/save.h"
#include "output.h"
#include "probe_files.h"

namespace kiln::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string normalized(std::string key) {
  for (char& c : key)
    if (c == '-') c = '_';
  return key;
}

Result<glm::vec3> vec3_of(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    return Error{ErrorCode::bad_input, where + " must be an array of 3 numbers"};
  return glm::vec3(j[0].get<float>(), j[1].get<float>(), j[2].get<float>());
}

Result<bake::AreaLight> area_light_of(const json& j, const std::string& where) {
  if (!j.is_object()) return Error{ErrorCode::bad_input, where + " must be an object"};
  bake::AreaLight l;
  const std::string type = j.value("type", std::string());
  if (type == "sphere") l.type = bake::AreaLightType::sphere;
  else if (type == "rectangle") l.type = bake::AreaLightType::rectangle;
  else if (type == "disk") l.type = bake::AreaLightType::disk;
  else if (type == "tube") l.type = bake::AreaLightType::tube;
  else return Error{ErrorCode::bad_input, where + ": type must be sphere, rectangle, disk or tube"};
  l.name = j.value("name", type);
  for (const auto& [key, value] : j.items()) {
    const std::string at = where + "." + key;
    auto vec = [&](glm::vec3& out) -> Result<void> {
      auto v = vec3_of(value, at);
      if (!v) return v.error();
      out = *v;
      return {};
    };
    Result<void> ok;
    if (key == "type" || key == "name") continue;
    else if (key == "radiance") ok = vec(l.radiance);
    else if (key == "position") ok = vec(l.position);
    else if (key == "end") ok = vec(l.end);
    else if (key == "normal") ok = vec(l.normal);
    else if (key == "edge_u") ok = vec(l.edge_u);
    else if (key == "edge_v") ok = vec(l.edge_v);
    else if (key == "radius" && value.is_number()) l.radius = value.get<float>();
    else if (key == "two_sided" && value.is_boolean()) l.two_sided = value.get<bool>();
    else return Error{ErrorCode::bad_input, at + ": unknown key or wrong type"};
    if (!ok) return ok.error();
  }
  if (l.type == bake::AreaLightType::disk && glm::length(l.normal) > 0) l.normal = glm::normalize(l.normal);
  return l;
}

// Applies the config's settings that the command line did not give; collects its area lights.
Result<void> apply_config(BakeArgs& args, std::vector<bake::AreaLight>& lights) {
  const std::string& file = args.config;
  std::ifstream in(file, std::ios::binary);
  if (!in) return bad_input(file, "cannot read the bake config");
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad_input(file, "not a JSON object");
  auto given = [&](const std::string& key) {
    for (const auto& g : args.given)
      if (normalized(g) == key) return true;
    return false;
  };
  for (const auto& [raw_key, value] : j.items()) {
    const std::string key = normalized(raw_key);
    auto wrong = [&](const char* what) { return bad_input(file, "\"" + raw_key + "\" must be " + what); };
    if (key == "area_lights") {
      if (!value.is_array()) return wrong("an array");
      for (std::size_t i = 0; i < value.size(); ++i) {
        auto l = area_light_of(value[i], "area_lights[" + std::to_string(i) + "]");
        if (!l) return bad_input(file, l.error().message);
        lights.push_back(*l);
      }
      continue;
    }
    if (given(key)) continue;
    auto number = [&](auto& out) -> Result<void> {
      if (!value.is_number()) return wrong("a number");
      out = value.get<std::decay_t<decltype(out)>>();
      return {};
    };
    auto flag = [&](bool& out) -> Result<void> {
      if (!value.is_boolean()) return wrong("true or false");
      out = value.get<bool>();
      return {};
    };
    Result<void> ok;
    if (key == "samples") ok = number(args.samples);
    else if (key == "bounces") ok = number(args.bounces);
    else if (key == "texel_samples") ok = number(args.texel_samples);
    else if (key == "seed") ok = number(args.seed);
    else if (key == "threads") ok = number(args.threads);
    else if (key == "env_intensity") ok = number(args.env_intensity);
    else if (key == "env_rotation") ok = number(args.env_rotation);
    else if (key == "ao_distance") ok = number(args.ao_distance);
    else if (key == "ao_falloff") ok = number(args.ao_falloff);
    else if (key == "sun_angle") ok = number(args.sun_angle);
    else if (key == "sun") {
      if (!value.is_array() || value.size() != 4) return wrong("[x, y, z, illuminance]");
      args.sun.clear();
      for (const auto& v : value) {
        if (!v.is_number()) return wrong("[x, y, z, illuminance]");
        args.sun.push_back(v.get<float>());
      }
    }
    else if (key == "validity_rays") ok = number(args.validity_rays);
    else if (key == "backface_fraction") ok = number(args.backface_fraction);
    else if (key == "texel_density") ok = number(args.atlas.texel_density);
    else if (key == "resolution") ok = number(args.atlas.resolution);
    else if (key == "padding") ok = number(args.atlas.padding);
    else if (key == "max_size") ok = number(args.atlas.max_size);
    else if (key == "pack_retries") ok = number(args.atlas.pack_retries);
    else if (key == "hard_angle") ok = number(args.atlas.hard_angle);
    else if (key == "denoise") ok = flag(args.denoise);
    else if (key == "no_seams") ok = flag(args.no_seams);
    else if (key == "no_dilate") ok = flag(args.no_dilate);
    else if (key == "preview") ok = flag(args.preview);
    else if (key == "packer") {
      if (!value.is_string() || (value != "kdtree" && value != "horizon")) return wrong("\"kdtree\" or \"horizon\"");
      args.atlas.packer = value.get<std::string>();
    } else if (key == "env") {
      if (!value.is_string()) return wrong("a file name");
      fs::path p = value.get<std::string>();
      args.env = (p.is_relative() ? fs::path(file).parent_path() / p : p).string();
    } else if (key == "sky") {
      auto v = vec3_of(value, "\"sky\"");
      if (!v) return bad_input(file, v.error().message);
      args.sky = {v->x, v->y, v->z};
    } else {
      return bad_input(file, "unknown setting \"" + raw_key + "\"");
    }
    if (!ok) return ok.error();
  }
  return {};
}

// Reinhard on E / (4 × mean valid E), sRGB-encoded: a picture of the lightmap, not a render.
std::vector<std::uint8_t> preview_rgb(const bake::Page& page) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < page.irradiance.size(); ++i) {
    if (page.state[i] != bake::TexelState::valid) continue;
    const glm::vec3 e = page.irradiance[i];
    sum += 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b;
    ++n;
  }
  const float scale = n > 0 && sum > 0 ? float(n / (4.0 * sum)) * 4.0f : 1.0f;
  std::vector<std::uint8_t> rgb(page.irradiance.size() * 3);
  for (std::size_t i = 0; i < page.irradiance.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = page.irradiance[i][c] * scale;
      v = v / (1.0f + v);
      v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      rgb[3 * i + c] = std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    }
  }
  return rgb;
}

json settings_json(const BakeArgs& a, const bake::BakeOptions& o) {
  json j;
  j["samples"] = o.samples;
  j["bounces"] = o.bounces;
  j["texel_samples"] = o.texel_samples;
  j["seed"] = o.seed;
  j["threads"] = o.threads;
  j["validity_rays"] = o.validity_rays;
  j["backface_fraction"] = o.backface_fraction;
  j["ao_distance"] = o.ao_distance;
  j["ao_falloff"] = o.ao_falloff;
  j["sun_angle"] = o.sun_angle_degrees;
  if (!a.sun.empty()) j["sun"] = a.sun;
  j["sky"] = {o.sky.x, o.sky.y, o.sky.z};
  j["env"] = a.env;
  j["env_intensity"] = o.environment_intensity;
  j["env_rotation"] = o.environment_rotation_degrees;
  j["denoise"] = o.denoise;
  j["dilate"] = o.dilate;
  j["seams"] = o.stitch_seams;
  j["texel_density"] = a.atlas.texel_density;
  j["resolution"] = a.atlas.resolution;
  j["padding"] = a.atlas.padding;
  j["packer"] = a.atlas.packer;
  j["max_size"] = a.atlas.max_size;
  j["pack_retries"] = a.atlas.pack_retries;
  j["hard_angle"] = a.atlas.hard_angle;
  j["area_lights"] = json::array();
  for (const auto& l : o.area_lights) {
    j["area_lights"].push_back({{"type", bake::to_string(l.type)},
                                {"name", l.name},
                                {"radiance", {l.radiance.x, l.radiance.y, l.radiance.z}},
                                {"position", {l.position.x, l.position.y, l.position.z}},
                                {"radius", l.radius}});
  }
  return j;
}

}  // namespace

int run_bake(const CommonArgs&, BakeArgs& args, ProgressReporter& progress) {
  const auto start = Clock::now();
  std::vector<std::pair<std::string, double>> stages;

  bake::BakeOptions options;
  if (!args.config.empty())
    if (auto r = apply_config(args, options.area_lights); !r) return fail(r.error());
  if (!args.sky.empty() && args.sky.size() != 3) return fail({ErrorCode::usage, "--sky takes three numbers R,G,B"});
  if (!args.sun.empty()) {
    const glm::vec3 d(args.sun[0], args.sun[1], args.sun[2]);
    if (args.sun.size() != 4 || !(glm::length(d) > 0.0f) || !(args.sun[3] >= 0.0f))
      return fail({ErrorCode::usage, "--sun takes a direction X,Y,Z (not zero) and an illuminance E >= 0"});
    scene::Light sun;
    sun.name = "sun";
    sun.type = scene::LightType::directional;
    sun.direction = glm::normalize(d);
    sun.intensity = args.sun[3];
    options.punctual_lights.push_back(sun);
  }

  // --probes: NX,NY,NZ, or one number, a spacing in metres (counts follow from the bounds), or "nodes".
  glm::ivec3 grid(0);
  double spacing = 0.0;
  if (!args.probes.empty() && args.probes != "nodes") {
    int nx = 0, ny = 0, nz = 0;
    char tail = 0;
    const bool counts = std::sscanf(args.probes.c_str(), "%d,%d,%d%c", &nx, &ny, &nz, &tail) == 3;
    if (counts && nx >= 1 && ny >= 1 && nz >= 1 && std::int64_t(nx) * ny * nz <= 100000) {
      grid = {nx, ny, nz};
    } else if (!counts && std::sscanf(args.probes.c_str(), "%lf%c", &spacing, &tail) == 1 && spacing > 0.0 &&
               std::isfinite(spacing)) {
    } else {
      return fail({ErrorCode::usage, "--probes takes NX,NY,NZ (each >= 1, at most 100000 probes), a spacing in "
                                     "metres, or 'nodes'"});
    }
  }

  auto t = Clock::now();
  scene::LoadOptions load_options;
  load_options.progress = progress.callback();
  auto loaded = scene::load_scene(args.scene, load_options);
  if (!loaded) return fail(loaded.error());
  const scene::Scene& s = *loaded;
  for (const auto& w : s.warnings) log::warn(s.path.string() + ": " + w.message);
  if (!args.env.empty()) {
    std::size_t bad = 0;
    auto env = probes::load_equirect(args.env, &bad);
    if (!env) return fail(env.error());
    if (bad > 0) log::warn(args.env + ": " + std::to_string(bad) + " non-finite or negative texels read as 0");
    options.environment = std::make_shared<probes::EquirectMap>(std::move(*env));
  }
  stages.push_back({"load", seconds_since(t)});

  t = Clock::now();
  auto built = bake::build_scene_atlas(s, atlas_options(args.atlas, progress.callback()));
  progress.finish();
  if (!built) return fail(built.error());
  const atlas::Atlas& a = built->atlas;
  for (const auto& w : a.warnings) log::warn(s.path.string() + ": " + w);
  stages.push_back({"atlas", seconds_since(t)});
  if (a.pages == 0) return fail(bad_input(s.path.string(), "nothing to lightmap (no lightmapped triangles)"));

  options.samples = args.samples;
  options.bounces = args.bounces;
  options.texel_samples = args.texel_samples;
  options.seed = args.seed;
  options.threads = args.threads;
  options.validity_rays = args.validity_rays;
  options.backface_fraction = args.backface_fraction;
  options.ao_distance = args.ao_distance;
  options.ao_falloff = args.ao_falloff;
  options.sun_angle_degrees = args.sun_angle;
  if (args.sky.size() == 3) options.sky = {args.sky[0], args.sky[1], args.sky[2]};
  options.environment_intensity = args.env_intensity;
  options.environment_rotation_degrees = args.env_rotation;
  options.denoise = args.denoise;
  options.dilate = !args.no_dilate;
  options.stitch_seams = !args.no_seams;
  options.hard_angle_degrees = args.atlas.hard_angle;
  options.progress = progress.callback();
  auto baked = bake::bake_lightmaps(s, a, built->instance_of_mesh, options);
  progress.finish();
  if (!baked) return fail(baked.error());
  for (const auto& w : baked->warnings) log::warn(s.path.string() + ": " + w);
  for (const auto& st : baked->stats.stages) stages.push_back({"bake_" + st.first, st.second});

  t = Clock::now();
  auto staged = StagedDirectory::open(args.output);
  if (!staged) return fail(staged.error());
  scene::SaveOptions save;
  save.atlas = bake::atlas_info(a);
  if (auto r = scene::save_glb(s, bake::atlas_updates(*built), staged->staged("scene.glb"), save); !r) {
    Error e = r.error();
    e.message = (fs::path(args.output) / "scene.glb").string() + ": cannot write the scene";
    return fail(e);
  }
  json pages = json::array();
  for (std::size_t p = 0; p < baked->pages.size(); ++p) {
    const bake::Page& page = baked->pages[p];
    const std::string name = "lightmap-" + std::to_string(p) + ".exr";
    if (auto r = bake::write_lightmap_exr(page, staged->staged(name)); !r) return fail(r.error());
    json pj = {{"page", p}, {"file", name}, {"width", page.width}, {"height", page.height}};
    if (args.preview) {
      const std::string png = "preview-" + std::to_string(p) + ".png";
      if (auto r = write_png(staged->staged(png), page.width, page.height, preview_rgb(page)); !r) return fail(r.error());
      pj["preview"] = png;
    }
    pages.push_back(pj);
  }
  stages.push_back({"write", seconds_since(t)});

  // Probes: the grid and the scene's probe nodes, captured in the baked scene.
  if (spacing > 0.0) {
    const glm::dvec3 size = s.bounds().size();
    for (int a = 0; a < 3; ++a) grid[a] = std::max(1, int(std::ceil(size[a] / spacing - 1e-9)));
    if (std::int64_t(grid.x) * grid.y * grid.z > 100000)
      return fail({ErrorCode::usage, "--probes: a spacing of " + args.probes + " m gives more than 100000 probes"});
  }
  std::vector<bake::ProbePoint> points = bake::probe_grid(s, grid);
  for (auto& p : bake::probe_nodes(s)) points.push_back(p);
  json probe_stats = nullptr;
  if (!points.empty()) {
    t = Clock::now();
    bake::ProbeCaptureOptions capture;
    capture.cube_size = args.probe_size;
    auto captured = bake::capture_probes(s, a, built->instance_of_mesh, *baked, options, points, capture);
    progress.finish();
    if (!captured) return fail(captured.error());
    ProbeFileOptions fo;
    fo.specular_samples = args.probe_samples;
    fo.irradiance_size = std::max(4, args.probe_size / 4);
    fo.irradiance_samples = 512;  // when --irradiance-method mc is asked of kiln probes; the bake uses SH
    std::error_code ec;
    fs::create_directories(staged->staged("probes"), ec);
    json list = json::array();
    std::size_t invalid = 0, moved = 0;
    for (std::size_t i = 0; i < captured->size(); ++i) {
      const auto& cp = (*captured)[i];
      json entry = {{"valid", false}};
      if (cp.valid) {
        const probes::EquirectMap map = probes::cube_to_equirect(cp.radiance, 4 * cp.radiance.size, 2 * cp.radiance.size);
        auto written = write_probe(*staged, "probes/", int(i), map, cp.radiance, fo);
        if (!written) return fail(written.error());
        entry = *written;
      } else {
        ++invalid;
      }
      moved += cp.moved;
      entry["position"] = {cp.position.x, cp.position.y, cp.position.z};
      entry["requested_position"] = {cp.point.position.x, cp.point.position.y, cp.point.position.z};
      entry["moved"] = cp.moved;
      entry["name"] = cp.point.name;
      entry["reflection"] = cp.point.reflection;
      list.push_back(entry);
    }
    json pm;
    pm["probes"] = list;
    if (auto r = write_dfg(*staged, "probes/", 128, pm); !r) return fail(r.error());
    pm["grid"] = {grid.x, grid.y, grid.z};
    pm["capture"] = {{"cube_size", args.probe_size}, {"samples_per_texel", capture.samples_per_texel},
                     {"specular_samples", args.probe_samples}, {"irradiance", fo.irradiance_method}};
    probe_stats = {{"probes", list.size()}, {"invalid_probes", invalid}, {"moved_probes", moved},
                   {"seconds", seconds_since(t)}};
    pm["stats"] = probe_stats;
    if (auto r = write_text(staged->staged("probes/probes.json"), pm.dump(2) + "\n"); !r) return fail(r.error());
    stages.push_back({"probes", seconds_since(t)});
  }

  const auto& st = baked->stats;
  json manifest;
  manifest["tool"] = {{"name", "kiln"}, {"version", KILN_VERSION}};
  manifest["input"] = {{"file", fs::absolute(s.path).lexically_normal().string()},
                       {"hash", "fnv1a64:" + file_hash(s.path)}};
  manifest["scene"] = "scene.glb";
  manifest["settings"] = settings_json(args, options);
  manifest["atlas"] = atlas_report(a, args.atlas, s, built->instance_of_mesh, 0.0);
  manifest["atlas"].erase("seconds");
  manifest["pages"] = pages;
  if (!probe_stats.is_null()) manifest["probes"] = {{"file", "probes/probes.json"}, {"stats", probe_stats}};
  manifest["layers"] =
      options.ao_distance > 0 ? json{"direct", "indirect", "ao", "state"} : json{"direct", "indirect", "state"};
  json stage_json = json::object();
  for (const auto& [name, secs] : stages) stage_json[name] = secs;
  const double wall = seconds_since(start);
  manifest["stats"] = {{"seconds", wall},
                       {"rays", st.rays},
                       {"rays_per_second", st.rays_per_second()},
                       {"closest_rays", st.closest_rays},
                       {"shadow_rays", st.shadow_rays},
                       {"stages", stage_json},
                       {"texels", st.texels},
                       {"valid_texels", st.valid_texels},
                       {"invalid_texels", st.invalid_texels},
                       {"sample_points", st.sample_points},
                       {"invalid_points", st.invalid_points},
                       {"far_side_points", st.far_side_points},
                       {"samples_per_texel", std::max(1, options.samples / options.texel_samples) * options.texel_samples}};
  std::vector<std::string> warnings;
  for (const auto& w : s.warnings) warnings.push_back(w.message);
  for (const auto& w : a.warnings) warnings.push_back(w);
  for (const auto& w : baked->warnings) warnings.push_back(w);
  manifest["warnings"] = warnings;
  if (auto r = write_text(staged->staged("bake.json"), manifest.dump(2) + "\n"); !r) return fail(r.error());
  if (auto r = staged->commit("bake.json"); !r) return fail(r.error());
  if (!args.depfile.empty()) {
    // Make syntax: spaces, '#' and '$' escaped; the config and the environment map count as inputs too.
    auto escape = [](const fs::path& p) {
      std::string out;
      for (char c : fs::absolute(p).lexically_normal().string()) {
        if (c == ' ' || c == '#' || c == '\\') out += '\\';
        if (c == '$') out += '$';
        out += c;
      }
      return out;
    };
    std::string text = escape(fs::path(args.output) / "bake.json") + ":";
    std::vector<fs::path> inputs = s.files;
    if (!args.config.empty()) inputs.push_back(args.config);
    if (!args.env.empty()) inputs.push_back(args.env);
    for (const auto& f : inputs) text += " \\\n  " + escape(f);
    if (auto r = write_text(args.depfile, text + "\n"); !r) return fail(r.error());
  }

  char line[256];
  std::snprintf(line, sizeof line,
                "bake: %zu texels (%zu invalid) on %d page(s), %.3g Mrays at %.3g Mrays/s, %.2f s",
                st.texels, st.invalid_texels, a.pages, double(st.rays) * 1e-6, st.rays_per_second() * 1e-6, wall);
  log::info(line);
  return 0;
}

}  // namespace kiln::cli
