// kiln/runtime/bake_data.h — what `kiln bake` wrote, read back for the preview.
//
// load_bake(DIR) reads DIR/bake.json, the scene it names (scene.glb, with TEXCOORD_1 and the page of each
// primitive), every lightmap page (RGB = irradiance E, state.Y = texel states) and, when the bake has
// probes, probes/probes.json with each probe's SH9, its specular cube levels and the DFG LUT. It checks
// that the files agree with each other (page count and sizes, probe files, cube sizes) and fails with one
// line naming the file and the problem. The runtime reads baked files only: it links kiln::scene and
// nothing else of ours.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/result.h"
#include "kiln/scene/scene.h"

namespace kiln::runtime {

// One lightmap page: texels[y * width + x] = (E.r, E.g, E.b, state), row 0 at v = 0 (glTF). The state is
// kiln::bake's TexelState: 0 outside every chart, 1 valid, 2 invalid (inside geometry), 3 dilated padding.
struct LightmapPage {
  std::filesystem::path file;
  int width = 0, height = 0;
  std::vector<glm::vec4> texels;
  // A bake with --directional: per texel, each channel's moment m = M / E (sh: R, G, B; dominant: the
  // luminance's for all three), world space (docs/bake.md "Directional lightmaps"). Empty otherwise.
  std::vector<glm::mat3> direction;
  // A bake with mixed lights: per texel, channel c = the visibility of the mixed light of channel c (the
  // EXR's shadowmask.R/G/B/A). Empty otherwise.
  std::vector<glm::vec4> shadowmask;
};

// A light the bake left out of the lightmaps' E (bake.json's mixed_lights): the runtime adds its direct
// light per pixel, unshadowed × the shadowmask's `channel`.
struct MixedLight {
  scene::Light light;  // world space; spot and point lights use position, directional and spot direction
  int channel = 0;
};

// A cube map level: six faces stacked vertically (+X, −X, +Y, −Y, +Z, −Z), each size × size, row 0 of a
// face at t = 0 (docs/formats.md "Units and conventions").
struct CubeLevel {
  int size = 0;
  std::vector<glm::vec3> texels;  // 6 × size × size
};

struct Probe {
  std::string name;
  glm::vec3 position{0.0f};
  glm::vec3 requested_position{0.0f};  // where the grid or node put it (position differs when moved)
  bool valid = false;
  bool moved = false;                  // it was inside geometry and was moved out to `position`
  bool reflection = false;          // placed by a node with extras.kiln.reflection_probe
  std::array<glm::vec3, 9> sh{};    // SH9 of incident radiance (as windowed by the bake)
  std::vector<CubeLevel> specular;  // level k: GGX perceptual roughness k / (levels − 1); may be empty
  // Grid probes with visibility: (mean, mean²) distance to the first surface per octahedral texel,
  // ProbeGrid::visibility_size² row-major (docs/formats.md); empty otherwise.
  std::vector<glm::vec2> moments;
};

// The probe grid of a bake (probes.json's grid, grid_origin, grid_spacing, visibility): probe (i, j, k) is
// BakeData::probes[i + counts.x (j + counts.y k)]. visibility_size 0: no grid with visibility.
struct ProbeGrid {
  glm::ivec3 counts{0};
  glm::vec3 origin{0.0f}, spacing{0.0f};
  int visibility_size = 0;
  float max_distance = 0.0f;
};

struct DfgTable {
  int width = 0, height = 0;      // column ↦ N·V, row from the top ↦ perceptual roughness
  std::vector<glm::vec2> texels;  // (scale, bias)
};

struct BakeData {
  std::filesystem::path dir;
  scene::Scene scene;
  std::vector<LightmapPage> pages;
  std::vector<Probe> probes;   // empty when the bake has none
  ProbeGrid grid;
  DfgTable dfg;                // empty when the bake has no probes
  std::vector<MixedLight> mixed_lights;
  glm::vec3 sky{0.0f};         // the bake's --sky radiance, for the background
  double texel_density = 0.0;  // texels per metre, from the manifest
};

// Reads a bake directory. Errors: bad_input for a missing, malformed or mismatched file.
Result<BakeData> load_bake(const std::filesystem::path& dir);

// Irradiance E(n) of SH9 radiance coefficients (Ramamoorthi & Hanrahan 2001; docs/formats.md's order).
glm::vec3 sh_irradiance(const std::array<glm::vec3, 9>& sh, const glm::vec3& n);

}  // namespace kiln::runtime
