// load_bake(): bake.json, scene.glb, lightmap pages and probes of a bake directory (bake_data.h).
#include "kiln/runtime/bake_data.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "kiln/core/exr.h"
#include "kiln/scene/load.h"

namespace kiln::runtime {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The named channels of a bake's EXR file (exr::read), every value finite.
Result<exr::Image> read_exr(const fs::path& path, const std::vector<std::string>& names,
                            const std::vector<float>& fallback) {
  const std::string file = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return bad_input(file, "missing (the bake directory is incomplete)");
  auto img = exr::read(path, names, fallback);
  if (!img) return img.error();
  for (const auto& ch : img->channels)
    for (float v : ch.values)
      if (!std::isfinite(v)) return bad_input(file, "holds a value that is not finite");
  return img;
}

// The directional layers bake.json's `layers` lists (shR, shG, shB or dominant), into page.direction.
Result<void> read_directional(LightmapPage& page, const json& manifest) {
  const json layers = manifest.value("layers", json::array());
  auto has = [&](const char* name) { return std::find(layers.begin(), layers.end(), name) != layers.end(); };
  std::vector<std::string> prefixes;
  if (has("shR") && has("shG") && has("shB")) prefixes = {"shR.", "shG.", "shB."};
  else if (has("dominant")) prefixes = {"dominant."};
  if (prefixes.empty()) return {};
  std::vector<std::string> names;
  for (const auto& p : prefixes)
    for (const char* a : {"X", "Y", "Z"}) names.push_back(p + a);
  auto img = read_exr(page.file, names, {});
  if (!img) return img.error();
  if (img->width != page.width || img->height != page.height)
    return bad_input(page.file.string(), "directional layers of another size");
  page.direction.resize(page.texels.size());
  for (std::size_t i = 0; i < page.direction.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = prefixes.size() == 3 ? std::size_t(c) : 0;
      page.direction[i][c] = {img->channels[3 * k].values[i], img->channels[3 * k + 1].values[i],
                              img->channels[3 * k + 2].values[i]};
    }
  return {};
}

Result<json> read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return bad_input(path.string(), "cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  json j = json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad_input(path.string(), "is not a JSON object");
  return j;
}

bool read_vec3(const json& j, glm::vec3& out) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) return false;
    out[i] = j[i].get<float>();
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}

// The shadowmask layers of a bake with mixed lights (bake.json's `layers` lists "shadowmask").
Result<void> read_shadowmask(LightmapPage& page, const json& manifest) {
  const json layers = manifest.value("layers", json::array());
  if (std::find(layers.begin(), layers.end(), "shadowmask") == layers.end()) return {};
  auto img = read_exr(page.file, {"shadowmask.R", "shadowmask.G", "shadowmask.B", "shadowmask.A"}, {});
  if (!img) return img.error();
  if (img->width != page.width || img->height != page.height)
    return bad_input(page.file.string(), "shadowmask layers of another size");
  page.shadowmask.resize(page.texels.size());
  for (std::size_t i = 0; i < page.shadowmask.size(); ++i)
    for (int c = 0; c < 4; ++c) page.shadowmask[i][c] = img->channels[std::size_t(c)].values[i];
  return {};
}

// bake.json's mixed_lights (written by kiln::output: name, type, channel, color, intensity, and position,
// range, direction and the spot's cone angles as the type has them).
Result<std::vector<MixedLight>> read_mixed_lights(const json& manifest, const std::string& file) {
  std::vector<MixedLight> out;
  const json list = manifest.value("mixed_lights", json::array());
  if (!list.is_array()) return bad_input(file, "\"mixed_lights\" is not an array");
  for (const json& j : list) {
    const std::string id = "mixed light " + std::to_string(out.size());
    if (!j.is_object()) return bad_input(file, id + " is not an object");
    MixedLight m;
    scene::Light& l = m.light;
    l.name = j.value("name", std::string());
    const std::string type = j.value("type", std::string());
    l.type = type == "directional" ? scene::LightType::directional
             : type == "spot"      ? scene::LightType::spot
                                   : scene::LightType::point;
    m.channel = j.value("channel", -1);
    l.intensity = j.value("intensity", -1.0f);
    l.range = j.value("range", 0.0f);
    l.inner_cone_angle = j.value("inner_cone_angle", 0.0f);
    l.outer_cone_angle = j.value("outer_cone_angle", 0.785398f);
    const bool needs_position = l.type != scene::LightType::directional;
    const bool needs_direction = l.type != scene::LightType::point;
    const bool ok = (type == "directional" || type == "spot" || type == "point") && m.channel >= 0 &&
                    m.channel < 4 && std::isfinite(l.intensity) && l.intensity >= 0.0f &&
                    read_vec3(j.value("color", json()), l.color) &&
                    (!needs_position || read_vec3(j.value("position", json()), l.position)) &&
                    (!needs_direction || read_vec3(j.value("direction", json()), l.direction));
    if (!ok) return bad_input(file, id + " ('" + l.name + "') lacks a type, channel 0-3, colour, intensity, position or direction");
    out.push_back(std::move(m));
  }
  return out;
}

Result<CubeLevel> read_cube(const fs::path& path) {
  auto img = read_exr(path, {"R", "G", "B"}, {});
  if (!img) return img.error();
  if (img->height != 6 * img->width)
    return bad_input(path.string(), "is " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                                        ", not a cube map of six stacked faces (width x 6 width)");
  CubeLevel level;
  level.size = img->width;
  level.texels.resize(std::size_t(img->width) * img->height);
  for (std::size_t i = 0; i < level.texels.size(); ++i)
    level.texels[i] = {img->channels[0].values[i], img->channels[1].values[i], img->channels[2].values[i]};
  return level;
}

// probes.json's grid with visibility: every grid probe that is valid must carry size² moments.
Result<void> read_grid(const json& pj, const std::string& where, BakeData& out) {
  if (!pj.contains("visibility")) return {};
  ProbeGrid g;
  const json counts = pj.value("grid", json::array());
  if (!counts.is_array() || counts.size() != 3 || !read_vec3(pj.value("grid_origin", json()), g.origin) ||
      !read_vec3(pj.value("grid_spacing", json()), g.spacing))
    return bad_input(where, "has visibility but no grid, grid_origin and grid_spacing");
  for (int a = 0; a < 3; ++a) g.counts[a] = counts[std::size_t(a)].is_number_integer() ? counts[std::size_t(a)].get<int>() : -1;
  g.visibility_size = pj["visibility"].value("size", 0);
  g.max_distance = pj["visibility"].value("max_distance", 0.0f);
  const long long n = (long long)g.counts.x * g.counts.y * g.counts.z;
  if (g.counts.x < 1 || g.counts.y < 1 || g.counts.z < 1 || n > (long long)out.probes.size() ||
      g.visibility_size < 1 || g.visibility_size > 64)
    return bad_input(where, "its grid and visibility do not fit its probes");
  for (long long i = 0; i < n; ++i) {
    const Probe& p = out.probes[std::size_t(i)];
    if (p.valid && p.moments.size() != std::size_t(g.visibility_size) * std::size_t(g.visibility_size))
      return bad_input(where, "probe " + std::to_string(i) + "'s visibility is not " +
                                  std::to_string(g.visibility_size) + "² texels");
  }
  out.grid = g;
  return {};
}

Result<void> load_probes(const fs::path& dir, const json& manifest, BakeData& out) {
  const fs::path file = dir / manifest.value("file", std::string("probes/probes.json"));
  auto pj = read_json(file);
  if (!pj) return pj.error();
  const fs::path pdir = file.parent_path();
  const std::string where = file.string();
  if (!pj->contains("probes") || !(*pj)["probes"].is_array()) return bad_input(where, "has no \"probes\" array");
  int cube_size = -1;
  std::size_t levels = 0;
  for (const auto& e : (*pj)["probes"]) {
    Probe p;
    const std::string id = "probe " + std::to_string(out.probes.size());
    if (!e.is_object() || !read_vec3(e.value("position", json()), p.position))
      return bad_input(where, id + " has no valid position");
    p.valid = e.value("valid", false);
    p.moved = e.value("moved", false);
    if (!read_vec3(e.value("requested_position", json()), p.requested_position)) p.requested_position = p.position;
    p.reflection = e.value("reflection", false);
    p.name = e.value("name", std::string());
    if (p.valid) {
      const json sh = e.value("sh", json());
      if (!sh.is_array() || sh.size() != 9) return bad_input(where, id + " needs 9 SH coefficients");
      for (int k = 0; k < 9; ++k)
        if (!read_vec3(sh[k], p.sh[k])) return bad_input(where, id + " has an SH coefficient that is not 3 numbers");
      const json spec = e.value("specular", json::array());
      for (const auto& name : spec) {
        if (!name.is_string()) return bad_input(where, id + ": specular lists a name that is not a string");
        auto level = read_cube(pdir / name.get<std::string>());
        if (!level) return level.error();
        const int expect = p.specular.empty() ? level->size : std::max(1, p.specular[0].size >> p.specular.size());
        if (level->size != expect)
          return bad_input((pdir / name.get<std::string>()).string(),
                           "is level " + std::to_string(p.specular.size()) + " of a chain that starts at " +
                               std::to_string(p.specular[0].size) + " but its faces are " +
                               std::to_string(level->size) + " wide");
        p.specular.push_back(std::move(*level));
      }
      if (!p.specular.empty()) {
        if (cube_size < 0) {
          cube_size = p.specular[0].size;
          levels = p.specular.size();
        } else if (cube_size != p.specular[0].size || levels != p.specular.size()) {
          return bad_input(where, id + "'s specular cube differs in size or levels from the first probe's");
        }
      }
    }
    if (p.valid && e.contains("visibility")) {
      const json mean = e["visibility"].value("mean", json::array()), mean2 = e["visibility"].value("mean2", json::array());
      if (!mean.is_array() || mean.size() != mean2.size())
        return bad_input(where, id + ": visibility has no mean and mean2 of one length");
      for (std::size_t k = 0; k < mean.size(); ++k) {
        if (!mean[k].is_number() || !mean2[k].is_number()) return bad_input(where, id + ": visibility holds a non-number");
        p.moments.push_back({mean[k].get<float>(), mean2[k].get<float>()});
      }
    }
    out.probes.push_back(std::move(p));
  }
  if (auto r = read_grid(*pj, where, out); !r) return r;
  if (pj->contains("dfg")) {
    const fs::path dfg_file = pdir / (*pj)["dfg"].value("file", std::string("dfg.exr"));
    auto img = read_exr(dfg_file, {"R", "G"}, {});
    if (!img) return img.error();
    out.dfg.width = img->width;
    out.dfg.height = img->height;
    out.dfg.texels.resize(std::size_t(img->width) * img->height);
    for (std::size_t i = 0; i < out.dfg.texels.size(); ++i)
      out.dfg.texels[i] = {img->channels[0].values[i], img->channels[1].values[i]};
  }
  return {};
}

}  // namespace

glm::vec3 sh_irradiance(const std::array<glm::vec3, 9>& c, const glm::vec3& n) {
  constexpr float kPi = 3.14159265358979f;
  const float a0 = kPi, a1 = 2.0f * kPi / 3.0f, a2 = kPi / 4.0f;
  const float x = n.x, y = n.y, z = n.z;
  return a0 * 0.282095f * c[0] + a1 * 0.488603f * (y * c[1] + z * c[2] + x * c[3]) +
         a2 * (1.092548f * (x * y * c[4] + y * z * c[5] + x * z * c[7]) + 0.315392f * (3.0f * z * z - 1.0f) * c[6] +
               0.546274f * (x * x - y * y) * c[8]);
}

Result<BakeData> load_bake(const fs::path& dir) {
  BakeData out;
  out.dir = dir;
  std::error_code ec;
  const fs::path manifest_file = dir / "bake.json";
  if (!fs::is_directory(dir, ec))
    return bad_input(dir.string(), "is not a directory (expected the output of kiln bake)");
  if (!fs::is_regular_file(manifest_file, ec))
    return bad_input(dir.string(), "is not a bake directory: it has no bake.json (run kiln bake SCENE -o DIR first)");
  auto manifest = read_json(manifest_file);
  if (!manifest) return manifest.error();
  const std::string mf = manifest_file.string();
  if (!manifest->contains("pages") || !(*manifest)["pages"].is_array() || (*manifest)["pages"].empty())
    return bad_input(mf, "has no \"pages\" list");

  const fs::path scene_file = dir / manifest->value("scene", std::string("scene.glb"));
  if (!fs::is_regular_file(scene_file, ec))
    return bad_input(scene_file.string(), "missing (the bake directory is incomplete)");
  scene::LoadOptions load;
  load.decode_normal_maps = true;
  auto scene = scene::load_scene(scene_file, load);
  if (!scene) return scene.error();
  out.scene = std::move(*scene);

  for (const auto& pj : (*manifest)["pages"]) {
    const std::size_t index = out.pages.size();
    if (!pj.is_object() || !pj.contains("file") || !pj["file"].is_string())
      return bad_input(mf, "page " + std::to_string(index) + " names no file");
    if (pj.value("page", -1) != int(index)) return bad_input(mf, "pages are not listed in order 0, 1, ...");
    LightmapPage page;
    page.file = dir / pj["file"].get<std::string>();
    auto img = read_exr(page.file, {"R", "G", "B", "state.Y"}, {0.0f, 0.0f, 0.0f, 1.0f});
    if (!img) return img.error();
    const int w = pj.value("width", 0), h = pj.value("height", 0);
    if (img->width != w || img->height != h)
      return bad_input(page.file.string(), "is " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                                               " but bake.json says " + std::to_string(w) + "x" + std::to_string(h) +
                                               ": the bake directory is mixed from two bakes");
    page.width = w;
    page.height = h;
    page.texels.resize(std::size_t(w) * h);
    for (std::size_t i = 0; i < page.texels.size(); ++i)
      page.texels[i] = {img->channels[0].values[i], img->channels[1].values[i], img->channels[2].values[i],
                        img->channels[3].values[i]};
    if (auto r = read_directional(page, *manifest); !r) return r.error();
    if (auto r = read_shadowmask(page, *manifest); !r) return r.error();
    out.pages.push_back(std::move(page));
  }
  for (const auto& inst : out.scene.instances) {
    if (inst.lightmap_page >= int(out.pages.size()))
      return bad_input(scene_file.string(), inst.name + " lives on lightmap page " +
                                                std::to_string(inst.lightmap_page) + " but bake.json lists " +
                                                std::to_string(out.pages.size()) +
                                                " page(s): the bake directory is mixed from two bakes");
    if (inst.lightmap_page >= 0 && inst.uv1.size() != inst.positions.size())
      return bad_input(scene_file.string(), inst.name + " has a lightmap page but no TEXCOORD_1");
  }

  auto mixed = read_mixed_lights(*manifest, mf);
  if (!mixed) return mixed.error();
  out.mixed_lights = std::move(*mixed);
  const json settings = manifest->value("settings", json::object());
  if (settings.contains("sky")) read_vec3(settings["sky"], out.sky);
  out.texel_density = settings.value("texel_density", 0.0);
  if (manifest->contains("probes") && (*manifest)["probes"].is_object()) {
    if (auto r = load_probes(dir, (*manifest)["probes"], out); !r) return r.error();
  }
  return out;
}

}  // namespace kiln::runtime
