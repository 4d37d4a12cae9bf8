// A whole bake into its directory (bake_directory.h): load, atlas, lightmaps, probes, then the files.
#include "kiln/output/bake_directory.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "kiln/bake/probe_capture.h"
#include "kiln/bake/scene_atlas.h"
#include "kiln/core/log.h"
#include "kiln/output/atlas_report.h"
#include "kiln/output/files.h"
#include "kiln/output/probe_files.h"
#include "lightmap_files.h"
#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"
#include "kiln/scene/load.h"
#include "kiln/scene/save.h"

namespace kiln::output {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

constexpr std::int64_t kMaxProbes = 100000;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The `probes` setting: NX,NY,NZ, a spacing in metres (the counts follow from the scene's bounds), or
// "nodes" or empty (the scene's probe nodes only).
struct ProbeSpec {
  glm::ivec3 counts{0};
  double spacing = 0.0;
};

// What a bake has made so far, as its stages fill it in.
struct Bake {
  explicit Bake(const BakeRequest& r) : request(r) {}
  const BakeRequest& request;
  Clock::time_point start = Clock::now();
  std::vector<std::pair<std::string, double>> stages;  // seconds per stage, in order
  std::optional<scene::Scene> scene;
  bake::BakeOptions options;
  ProbeSpec probes;
  LightmapFormats formats;
  std::optional<bake::SceneAtlas> built;
  std::optional<bake::Lightmaps> lightmaps;
  std::vector<std::string> warnings;
  json pages = json::array();
  json probe_stats = nullptr;

  void warn(const std::string& message) {
    log::warn(scene->path.string() + ": " + message);
    warnings.push_back(message);
  }
};

Result<ProbeSpec> parse_probes(const std::string& spec) {
  ProbeSpec out;
  if (spec.empty() || spec == "nodes") return out;
  int nx = 0, ny = 0, nz = 0;
  char tail = 0;
  const bool counts = std::sscanf(spec.c_str(), "%d,%d,%d%c", &nx, &ny, &nz, &tail) == 3;
  if (counts && nx >= 1 && ny >= 1 && nz >= 1 && std::int64_t(nx) * ny * nz <= kMaxProbes) {
    out.counts = {nx, ny, nz};
    return out;
  }
  if (!counts && std::sscanf(spec.c_str(), "%lf%c", &out.spacing, &tail) == 1 && out.spacing > 0.0 &&
      std::isfinite(out.spacing))
    return out;
  return Error{ErrorCode::usage,
               "probes takes NX,NY,NZ (each >= 1, at most 100000 probes), a spacing in metres, or 'nodes'"};
}

Result<glm::ivec3> probe_counts(const ProbeSpec& spec, const scene::Scene& s, const std::string& text) {
  if (spec.spacing <= 0.0) return spec.counts;
  glm::ivec3 grid;
  const glm::dvec3 size = s.bounds().size();
  for (int a = 0; a < 3; ++a) grid[a] = std::max(1, int(std::ceil(size[a] / spec.spacing - 1e-9)));
  if (std::int64_t(grid.x) * grid.y * grid.z > kMaxProbes)
    return Error{ErrorCode::usage, "probes: a spacing of " + text + " m gives more than 100000 probes"};
  return grid;
}

// --debug-dir: every page after each stage, as <stage>-<page>.exr; a file that cannot be written is a
// warning, as the bake itself goes on.
std::function<void(std::string_view, const std::vector<bake::Page>&)> debug_writer(const fs::path& dir) {
  return [dir](std::string_view stage, const std::vector<bake::Page>& pages) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    for (std::size_t p = 0; p < pages.size(); ++p) {
      const fs::path file = dir / (std::string(stage) + "-" + std::to_string(p) + ".exr");
      if (auto r = bake::write_debug_exr(pages[p], file); !r) log::warn(r.error().message);
    }
  };
}

// The settings are checked before anything is read, so a bad one fails at once.
Result<void> load(Bake& b) {
  const auto t = Clock::now();
  BakeSettings checked = b.request.settings;
  for (const Setting& row : bake_settings(checked))
    if (auto why = check(row)) return Error{ErrorCode::usage, row.key() + " " + *why};
  auto options = bake_options(b.request.settings, b.request.progress);
  if (!options) return options.error();
  b.options = std::move(*options);
  if (!b.request.settings.debug_dir.empty()) b.options.on_stage = debug_writer(b.request.settings.debug_dir);
  auto probes = parse_probes(b.request.settings.probes);
  if (!probes) return probes.error();
  b.probes = *probes;
  const BakeSettings& set = b.request.settings;
  auto formats = parse_formats(set.format, set.ktx2_format, set.mips, set.embed);
  if (!formats) return formats.error();
  b.formats = *formats;
  b.formats.directional = b.options.directional;
  scene::LoadOptions load_options;
  load_options.progress = b.request.progress;
  auto loaded = scene::load_scene(b.request.scene, load_options);
  if (!loaded) return loaded.error();
  b.scene = std::move(*loaded);
  for (const auto& w : b.scene->warnings) b.warn(w.message);
  const std::string& env = b.request.settings.env;
  if (!env.empty()) {
    std::size_t bad = 0;
    auto map = probes::load_equirect(env, &bad);
    if (!map) return map.error();
    if (bad > 0) log::warn(env + ": " + std::to_string(bad) + " non-finite or negative texels read as 0");
    b.options.environment = std::make_shared<probes::EquirectMap>(std::move(*map));
  }
  b.stages.push_back({"load", seconds_since(t)});
  return {};
}

Result<void> build_atlas_and_bake(Bake& b) {
  auto t = Clock::now();
  auto built = bake::build_scene_atlas(*b.scene, atlas_options(b.request.settings.atlas, b.request.progress));
  if (!built) return built.error();
  b.built = std::move(*built);
  for (const auto& w : b.built->atlas.warnings) b.warn(w);
  b.stages.push_back({"atlas", seconds_since(t)});
  if (b.built->atlas.pages == 0)
    return bad_input(b.scene->path.string(), "nothing to lightmap (no lightmapped triangles)");
  auto baked = bake::bake_lightmaps(*b.scene, b.built->atlas, b.built->instance_of_mesh, b.options);
  if (!baked) return baked.error();
  b.lightmaps = std::move(*baked);
  for (const auto& w : b.lightmaps->warnings) b.warn(w);
  for (const auto& st : b.lightmaps->stats.stages) b.stages.push_back({"bake_" + st.first, st.second});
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

// The pages first, so that scene.glb can name (or embed) their files.
Result<void> write_scene_and_pages(Bake& b, const StagedDirectory& staged) {
  const auto t = Clock::now();
  scene::SaveOptions save;
  save.atlas = bake::atlas_info(b.built->atlas);
  for (std::size_t p = 0; p < b.lightmaps->pages.size(); ++p) {
    const bake::Page& page = b.lightmaps->pages[p];
    auto files = write_page_files(page, int(p), b.formats, staged);
    if (!files) return files.error();
    if (b.request.settings.preview) {
      const std::string png = "preview-" + std::to_string(p) + ".png";
      if (auto r = write_png(staged.staged(png), page.width, page.height, preview_rgb(page)); !r) return r;
      files->entry["preview"] = png;
    }
    b.pages.push_back(files->entry);
    save.lightmaps.push_back(std::move(files->glb));
  }
  if (auto r = scene::save_glb(*b.scene, bake::atlas_updates(*b.built), staged.staged("scene.glb"), save); !r)
    return Error{r.error().code, (b.request.output / "scene.glb").string() + ": cannot write the scene"};
  b.stages.push_back({"write", seconds_since(t)});
  return {};
}

json probe_entry(const bake::CapturedProbe& cp, json entry) {
  entry["position"] = {cp.position.x, cp.position.y, cp.position.z};
  entry["requested_position"] = {cp.point.position.x, cp.point.position.y, cp.point.position.z};
  entry["moved"] = cp.moved;
  entry["name"] = cp.point.name;
  entry["reflection"] = cp.point.reflection;
  return entry;
}

// The grid and the scene's probe nodes, captured in the baked scene, into probes/.
Result<void> write_probes(Bake& b, const StagedDirectory& staged) {
  const auto t = Clock::now();
  const BakeSettings& set = b.request.settings;
  auto grid = probe_counts(b.probes, *b.scene, set.probes);
  if (!grid) return grid.error();
  std::vector<bake::ProbePoint> points = bake::probe_grid(*b.scene, *grid);
  for (auto& p : bake::probe_nodes(*b.scene)) points.push_back(p);
  if (points.empty()) return {};
  bake::ProbeCaptureOptions capture;
  capture.cube_size = set.probe_size;
  // The grid's cell centres (bake::probe_grid) and, for its probes' visibility, 1.5 cell diagonals.
  const scene::Bounds bounds = b.scene->bounds();
  const glm::vec3 spacing = grid->x > 0 && !bounds.empty() ? glm::vec3(bounds.size()) / glm::vec3(*grid) : glm::vec3(0.0f);
  const glm::vec3 origin = bounds.empty() ? glm::vec3(0.0f) : glm::vec3(bounds.min) + 0.5f * spacing;
  capture.visibility_distance = 1.5f * glm::length(spacing);
  const auto& built = *b.built;
  auto captured =
      bake::capture_probes(*b.scene, built.atlas, built.instance_of_mesh, *b.lightmaps, b.options, points, capture);
  if (!captured) return captured.error();
  ProbeFileOptions fo;
  fo.specular_samples = set.probe_samples;
  fo.irradiance_size = std::max(4, set.probe_size / 4);
  fo.irradiance_samples = 512;  // used only with the mc method, which kiln probes offers; the bake uses SH
  std::error_code ec;
  fs::create_directories(staged.staged("probes"), ec);
  json list = json::array();
  std::size_t invalid = 0, moved = 0;
  for (std::size_t i = 0; i < captured->size(); ++i) {
    const auto& cp = (*captured)[i];
    json entry = {{"valid", false}};
    if (cp.valid) {
      const auto map = probes::cube_to_equirect(cp.radiance, 4 * cp.radiance.size, 2 * cp.radiance.size);
      auto written = write_probe(staged, "probes/", int(i), map, cp.radiance, fo);
      if (!written) return written.error();
      entry = *written;
    } else {
      ++invalid;
    }
    moved += cp.moved;
    if (!cp.moments.empty()) {
      json mean = json::array(), mean2 = json::array();
      for (const glm::vec2& m : cp.moments) mean.push_back(m.x), mean2.push_back(m.y);
      entry["visibility"] = {{"mean", mean}, {"mean2", mean2}};
    }
    list.push_back(probe_entry(cp, entry));
  }
  json pm;
  pm["probes"] = list;
  if (auto r = write_dfg(staged, "probes/", 128, pm); !r) return r;
  pm["grid"] = json::array({grid->x, grid->y, grid->z});
  if (capture.visibility_distance > 0.0f) {
    pm["grid_origin"] = {origin.x, origin.y, origin.z};
    pm["grid_spacing"] = {spacing.x, spacing.y, spacing.z};
    pm["visibility"] = {{"size", capture.visibility_size},
                        {"max_distance", capture.visibility_distance},
                        {"rays_per_texel", capture.visibility_rays},
                        {"mapping", "octahedral"}};
  }
  pm["capture"] = {{"cube_size", set.probe_size},
                   {"samples_per_texel", capture.samples_per_texel},
                   {"specular_samples", set.probe_samples},
                   {"irradiance", fo.irradiance_method}};
  b.probe_stats = {
      {"probes", list.size()}, {"invalid_probes", invalid}, {"moved_probes", moved}, {"seconds", seconds_since(t)}};
  pm["stats"] = b.probe_stats;
  if (auto r = write_text(staged.staged("probes/probes.json"), pm.dump(2) + "\n"); !r) return r;
  b.stages.push_back({"probes", seconds_since(t)});
  return {};
}

json stats_json(const Bake& b) {
  const bake::BakeStats& st = b.lightmaps->stats;
  json stages = json::object();
  for (const auto& [name, secs] : b.stages) stages[name] = secs;
  const double valid = double(std::max<std::size_t>(1, st.valid_texels));
  json j = {{"seconds", seconds_since(b.start)},
            {"rays", st.rays},
            {"rays_per_second", st.rays_per_second()},
            {"closest_rays", st.closest_rays},
            {"shadow_rays", st.shadow_rays},
            {"stages", stages},
            {"texels", st.texels},
            {"valid_texels", st.valid_texels},
            {"invalid_texels", st.invalid_texels},
            {"sample_points", st.sample_points},
            {"invalid_points", st.invalid_points},
            {"far_side_points", st.far_side_points},
            {"samples", st.samples},
            {"samples_per_valid_texel", double(st.samples) / valid}};
  if (b.options.indirect == bake::Indirect::cache) {
    j["passes"] = st.passes;
    j["pass_energy"] = st.pass_energy;
    j["noise"] = {
        {"target", b.options.noise}, {"median", st.noise.median}, {"p90", st.noise.p90}, {"p99", st.noise.p99}};
  }
  return j;
}

// What a runtime needs to light each mixed light per pixel: the glTF light's parameters, in world space,
// and its shadowmask channel.
json mixed_lights_json(const std::vector<bake::MixedLight>& mixed, float sun_angle_degrees) {
  json list = json::array();
  for (const bake::MixedLight& m : mixed) {
    const scene::Light& l = m.light;
    const char* type = l.type == scene::LightType::directional ? "directional"
                       : l.type == scene::LightType::spot      ? "spot"
                                                               : "point";
    json j = {{"name", l.name},
              {"type", type},
              {"channel", m.channel},
              {"color", {l.color.r, l.color.g, l.color.b}},
              {"intensity", l.intensity}};
    if (l.type == scene::LightType::directional) {
      j["direction"] = {l.direction.x, l.direction.y, l.direction.z};
      j["angle_degrees"] = sun_angle_degrees;
    } else {
      j["position"] = {l.position.x, l.position.y, l.position.z};
      j["range"] = l.range;
    }
    if (l.type == scene::LightType::spot) {
      j["direction"] = {l.direction.x, l.direction.y, l.direction.z};
      j["inner_cone_angle"] = l.inner_cone_angle;
      j["outer_cone_angle"] = l.outer_cone_angle;
    }
    list.push_back(std::move(j));
  }
  return list;
}

json manifest_json(const Bake& b) {
  const scene::Scene& s = *b.scene;
  json m;
  m["tool"] = {{"name", "kiln"}, {"version", KILN_VERSION}};
  m["input"] = {{"file", fs::absolute(s.path).lexically_normal().string()}, {"hash", "fnv1a64:" + file_hash(s.path)}};
  m["scene"] = "scene.glb";
  m["settings"] = bake_settings_json(b.request.settings);
  m["atlas"] = atlas_report(b.built->atlas, b.request.settings.atlas.packer, s, b.built->instance_of_mesh, 0.0);
  m["atlas"].erase("seconds");
  m["pages"] = b.pages;
  if (!b.probe_stats.is_null()) m["probes"] = {{"file", "probes/probes.json"}, {"stats", b.probe_stats}};
  json layers = {"direct", "indirect"};
  if (b.options.ao_distance > 0) layers.push_back("ao");
  if (b.options.directional == bake::Directional::sh) layers.insert(layers.end(), {"shR", "shG", "shB"});
  if (b.options.directional == bake::Directional::dominant) layers.push_back("dominant");
  if (!b.lightmaps->mixed.empty()) layers.push_back("shadowmask");
  layers.push_back("state");
  m["layers"] = layers;
  m["mixed_lights"] = mixed_lights_json(b.lightmaps->mixed, b.options.sun_angle_degrees);
  m["stats"] = stats_json(b);
  m["warnings"] = b.warnings;
  return m;
}

// Make syntax: the manifest depends on the scene's files, the config and the environment map; spaces,
// '#' and '\' are escaped, '$' doubled.
Result<void> write_depfile(const Bake& b) {
  auto escape = [](const fs::path& p) {
    std::string out;
    for (char c : fs::absolute(p).lexically_normal().string()) {
      if (c == ' ' || c == '#' || c == '\\') out += '\\';
      if (c == '$') out += '$';
      out += c;
    }
    return out;
  };
  std::string text = escape(b.request.output / "bake.json") + ":";
  std::vector<fs::path> inputs = b.scene->files;
  if (!b.request.config.empty()) inputs.push_back(b.request.config);
  if (!b.request.settings.env.empty()) inputs.push_back(b.request.settings.env);
  for (const auto& f : inputs) text += " \\\n  " + escape(f);
  return write_text(b.request.settings.depfile, text + "\n");
}

// Every file staged, relative to the directory, sorted, `last` at the end.
std::vector<std::string> staged_files(const StagedDirectory& staged, const std::string& last) {
  std::vector<std::string> files;
  std::error_code ec;
  const fs::path root = staged.staged("");
  for (const auto& e : fs::recursive_directory_iterator(root, ec))
    if (e.is_regular_file() && e.path().filename() != last) files.push_back(e.path().lexically_relative(root).string());
  std::sort(files.begin(), files.end());
  files.push_back(last);
  return files;
}

BakeSummary summary_of(const Bake& b, std::vector<std::string> files) {
  const bake::BakeStats& st = b.lightmaps->stats;
  BakeSummary out;
  out.pages = b.built->atlas.pages;
  out.texels = st.texels;
  out.invalid_texels = st.invalid_texels;
  out.probes = b.probe_stats.is_null() ? 0 : b.probe_stats["probes"].get<std::size_t>();
  out.rays = st.rays;
  out.rays_per_second = st.rays_per_second();
  out.seconds = seconds_since(b.start);
  out.warnings = b.warnings;
  out.files = std::move(files);
  return out;
}

}  // namespace

Result<BakeSummary> bake_directory(const BakeRequest& request) {
  Bake b{request};
  if (auto r = load(b); !r) return r.error();
  if (auto r = build_atlas_and_bake(b); !r) return r.error();
  auto staged = StagedDirectory::open(request.output);
  if (!staged) return staged.error();
  if (auto r = write_scene_and_pages(b, *staged); !r) return r.error();
  if (auto r = write_probes(b, *staged); !r) return r.error();
  if (auto r = write_text(staged->staged("bake.json"), manifest_json(b).dump(2) + "\n"); !r) return r.error();
  std::vector<std::string> files = staged_files(*staged, "bake.json");
  if (auto r = staged->commit("bake.json"); !r) return r.error();
  if (!request.settings.depfile.empty())
    if (auto r = write_depfile(b); !r) return r.error();
  return summary_of(b, std::move(files));
}

}  // namespace kiln::output
