// kiln/probes/environment.h — distant environments as equirectangular radiance maps.
//
// Mapping (docs/formats.md "Units and conventions"): direction d ↦ u = 0.5 + atan2(d.x, −d.z) / 2π,
// v = acos(d.y) / π, v = 0 the top row (+Y). Texel (i, j) covers u ∈ [i/W, (i+1)/W], v ∈ [j/H, (j+1)/H];
// its exact solid angle is Δφ · (cos θ₀ − cos θ₁) with θ = π v.
#pragma once

#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/result.h"

namespace kiln::probes {

struct EquirectMap {
  int width = 0, height = 0;
  std::vector<glm::vec3> radiance;  // linear RGB, row-major from the top row
  const glm::vec3& at(int x, int y) const { return radiance[std::size_t(y) * width + x]; }
};

// Reads an equirectangular map as linear RGB: .exr with OpenEXR (channels R, G, B, or Y for grey), any
// other file (.hdr) with OpenImageIO. Non-finite or negative texels become 0 and are counted in
// `*bad_texels` when given.
Result<EquirectMap> load_equirect(const std::filesystem::path& path, std::size_t* bad_texels = nullptr);

// A map of constant radiance (tests, the furnace).
EquirectMap constant_equirect(int width, int height, glm::vec3 radiance);

glm::vec2 direction_to_equirect(const glm::vec3& d);              // (u, v) in [0, 1]²
glm::vec3 equirect_to_direction(const glm::vec2& uv);             // unit
glm::vec3 texel_direction(const EquirectMap& map, int x, int y);  // the texel centre's direction
double texel_solid_angle(const EquirectMap& map, int y);          // steradians; all texels of a row alike

}  // namespace kiln::probes
