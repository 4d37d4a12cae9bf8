// `kiln info SCENE [--json]`: what the scene holds and what would be lightmapped.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "kiln/core/log.h"
#include "kiln/scene/load.h"
#include "kiln/scene/stats.h"

namespace kiln::cli {

namespace {

using nlohmann::json;

json vec(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }
json vec(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }
json vec(const glm::vec4& v) { return json::array({v.x, v.y, v.z, v.w}); }

std::string fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

json lights_json(const scene::Scene& s) {
  json lights = json::array();
  for (const auto& l : s.lights) {
    json lj = {{"name", l.name},
               {"type", std::string(scene::to_string(l.type))},
               {"color", vec(l.color)},
               {"intensity", l.intensity},
               {"range", l.range},
               {"mixed", l.mixed}};
    if (l.type != scene::LightType::directional) lj["position"] = vec(l.position);
    if (l.type != scene::LightType::point) lj["direction"] = vec(l.direction);
    if (l.type == scene::LightType::spot) {
      lj["inner_cone_angle"] = l.inner_cone_angle;
      lj["outer_cone_angle"] = l.outer_cone_angle;
    }
    lights.push_back(lj);
  }
  return lights;
}

json to_json(const scene::Scene& s, const scene::SceneStats& st, const std::vector<scene::Diagnostic>& warnings) {
  json j;
  j["file"] = s.path.string();
  j["format"] = std::string(scene::to_string(s.format));
  j["instances"] = json::array();
  for (std::size_t i = 0; i < s.instances.size(); ++i) {
    const auto& inst = s.instances[i];
    const auto& is = st.instances[i];
    j["instances"].push_back({{"name", inst.name},
                              {"node", inst.node},
                              {"mesh", inst.mesh},
                              {"primitive", inst.primitive},
                              {"material", inst.material},
                              {"triangles", is.triangles},
                              {"vertices", is.vertices},
                              {"area_m2", is.area},
                              {"normals", !inst.normals.empty()},
                              {"uv0", !inst.uv0.empty()},
                              {"lightmapped", inst.lightmapped},
                              {"lightmap_scale", inst.lightmap_scale},
                              {"degenerate_triangles", is.degenerate_triangles},
                              {"non_manifold_edges", is.non_manifold_edges},
                              {"emissive_triangles", is.emissive_triangles}});
  }
  j["materials"] = json::array();
  for (const auto& m : s.materials) {
    j["materials"].push_back({{"name", m.name},
                              {"base_color", vec(m.base_color)},
                              {"base_color_texture", m.base_color_texture.image},
                              {"metallic", m.metallic},
                              {"roughness", m.roughness},
                              {"emissive", vec(m.emissive)},
                              {"emissive_texture", m.emissive_texture.image},
                              {"alpha_mode", std::string(scene::to_string(m.alpha_mode))},
                              {"alpha_cutoff", m.alpha_cutoff},
                              {"double_sided", m.double_sided}});
  }
  j["lights"] = lights_json(s);
  j["probes"] = json::array();
  for (const auto& p : s.probe_nodes)
    j["probes"].push_back(
        {{"name", p.name}, {"node", p.node}, {"position", vec(p.position)}, {"reflection", p.reflection}});
  j["images"] = json::array();
  for (const auto& img : s.images) {
    j["images"].push_back({{"name", img.name},
                           {"source", img.source},
                           {"width", img.width},
                           {"height", img.height},
                           {"decoded", !img.texels.empty()}});
  }
  j["totals"] = {{"instances", s.instances.size()},
                 {"triangles", st.triangles},
                 {"lightmapped_instances", st.lightmapped_instances},
                 {"lightmapped_triangles", st.lightmapped_triangles},
                 {"materials", s.materials.size()},
                 {"lights", s.lights.size()},
                 {"emissive_triangles", st.emissive_triangles},
                 {"emitted_power", vec(st.emitted_power)},
                 {"instances_without_normals", st.instances_without_normals},
                 {"instances_without_uv0", st.instances_without_uv0},
                 {"degenerate_triangles", st.degenerate_triangles},
                 {"non_manifold_edges", st.non_manifold_edges}};
  j["bounds"] = {{"min", vec(st.bounds.min)}, {"max", vec(st.bounds.max)}, {"size", vec(st.bounds.size())}};
  j["warnings"] = json::array();
  for (const auto& w : warnings) j["warnings"].push_back({{"code", w.code}, {"message", w.message}});
  return j;
}

void print_text(std::ostream& out, const scene::Scene& s, const scene::SceneStats& st) {
  const auto b = st.bounds;
  out << "scene       " << s.path.string() << " (" << scene::to_string(s.format) << ")\n";
  out << "bounds      " << fmt("min (%.4g, %.4g, %.4g)", b.min.x, b.min.y, b.min.z)
      << fmt(" max (%.4g, %.4g, %.4g)", b.max.x, b.max.y, b.max.z)
      << fmt(" size %.4g x %.4g x %.4g m\n", b.size().x, b.size().y, b.size().z);
  out << "instances   " << s.instances.size() << " (" << st.lightmapped_instances << " lightmapped, "
      << s.instances.size() - st.lightmapped_instances << " excluded: probes light them)\n";
  out << "triangles   " << st.triangles << " (" << st.lightmapped_triangles << " lightmapped)\n";
  out << "materials   " << s.materials.size() << "\n";
  out << "lights      " << s.lights.size() << "\n";
  for (const auto& l : s.lights) {
    out << "  " << scene::to_string(l.type) << " '" << l.name << "' colour "
        << fmt("(%.3g, %.3g, %.3g)", l.color.r, l.color.g, l.color.b) << " intensity " << l.intensity;
    if (l.type != scene::LightType::directional)
      out << fmt(" at (%.4g, %.4g, %.4g)", l.position.x, l.position.y, l.position.z);
    if (l.type != scene::LightType::point)
      out << fmt(" towards (%.3g, %.3g, %.3g)", l.direction.x, l.direction.y, l.direction.z);
    if (l.mixed) out << ", mixed (shadowmask)";
    out << "\n";
  }
  if (!s.probe_nodes.empty()) {
    out << "probes      " << s.probe_nodes.size() << " placed in the scene\n";
    for (const auto& p : s.probe_nodes)
      out << "  " << (p.reflection ? "reflection probe '" : "probe '") << p.name << "'"
          << fmt(" at (%.4g, %.4g, %.4g)", p.position.x, p.position.y, p.position.z) << "\n";
  }
  out << "emissive    " << st.emissive_triangles << " triangles, power "
      << fmt("(%.4g, %.4g, %.4g)", st.emitted_power.x, st.emitted_power.y, st.emitted_power.z) << " (RGB, pi L A)\n";
  out << "missing     normals on " << st.instances_without_normals << " instances, TEXCOORD_0 on "
      << st.instances_without_uv0 << " instances\n";
  out << "\n  #  triangles  material              lightmap  normals uv0  name\n";
  for (std::size_t i = 0; i < s.instances.size(); ++i) {
    const auto& inst = s.instances[i];
    char line[256];
    std::snprintf(
        line, sizeof line, "%3zu %10zu  %-20.20s  %-8s  %-7s %-4s %s\n", i, st.instances[i].triangles,
        s.materials[inst.material].name.c_str(),
        inst.lightmapped ? (inst.lightmap_scale != 1.0f ? fmt("x%.3g", inst.lightmap_scale).c_str() : "yes") : "no",
        inst.normals.empty() ? "no" : "yes", inst.uv0.empty() ? "no" : "yes", inst.name.c_str());
    out << line;
  }
}

}  // namespace

int run_info(const CommonArgs&, const InfoArgs& args, ProgressReporter& progress) {
  scene::LoadOptions options;
  options.progress = progress.callback();
  auto loaded = scene::load_scene(args.scene, options);
  progress.finish();
  if (!loaded) return fail(loaded.error());
  const scene::Scene& s = *loaded;
  scene::SceneStats st = scene::compute_stats(s);

  std::vector<scene::Diagnostic> warnings = s.warnings;
  warnings.insert(warnings.end(), st.warnings.begin(), st.warnings.end());
  for (const auto& w : warnings) log::warn(s.path.string() + ": " + w.message);

  if (args.json) {
    std::cout << to_json(s, st, warnings).dump(2) << std::endl;
  } else {
    print_text(std::cout, s, st);
  }
  return 0;
}

}  // namespace kiln::cli
