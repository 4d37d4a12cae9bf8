// kiln/probes/volume.h — irradiance anywhere in a grid of probes, without light leaking through walls.
//
// Each probe holds SH9 radiance and, optionally, its visibility: over an octahedral map of
// visibility_size² directions (Cigolle et al. 2014, octahedral_encode below), the mean distance from the
// probe to the first surface and the mean of its square, rays that hit nothing counting max_distance. At a
// point x with normal n, the eight probes of x's grid cell are blended with
//   w = trilinear(x) × side × visibility
//   side       = ((1 + n·ω) / 2)² + 0.2, ω the unit vector from x towards the probe (a probe behind the
//                surface counts less, never nothing)
//   visibility = 1 where r ≤ μ, else Chebyshev's bound σ² / (σ² + (r − μ)²), cubed: r the distance from the
//                probe to x (moved along n by a tenth of the smallest spacing, so the surface x lies on does
//                not hide it), μ and σ² = mean² − μ² the probe's moments in the direction of x
// as DDGI weighs its probes at run time (Majercik et al. 2019), but from moments baked with the probe.
// The trilinear weight is floored at 10⁻⁴, so the cell's other valid probes answer at the spot of an
// invalid one (invalid probes weigh 0); where every weight vanishes, the trilinear weights alone.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "kiln/probes/sh.h"

namespace kiln::probes {

// A unit direction to [0, 1]²: the octahedron |x| + |y| + |z| = 1 unfolded, its lower half folded out
// over the corners; and back.
glm::vec2 octahedral_encode(const glm::vec3& d);
glm::vec3 octahedral_decode(const glm::vec2& uv);

struct VolumeProbe {
  glm::vec3 position{0.0f};  // where it was captured (moved out of geometry, maybe)
  bool valid = false;
  SH9 sh;
  std::vector<glm::vec2> moments;  // visibility_size² texels, row-major in (u, v): (mean distance, mean distance²)
};

struct ProbeVolume {
  glm::ivec3 counts{0};       // probes along x, y, z; probe (i, j, k) is probes[i + counts.x (j + counts.y k)]
  glm::vec3 origin{0.0f};     // the grid position of probe (0, 0, 0)
  glm::vec3 spacing{1.0f};    // between neighbouring grid positions
  int visibility_size = 0;    // 0: no visibility (its weight is left out)
  float max_distance = 0.0f;  // what a visibility ray that hit nothing counts
  std::vector<VolumeProbe> probes;
};

// A probe's (mean, mean²) distance towards `direction` (unit, from the probe), bilinear over the map.
glm::vec2 visibility_moments(const ProbeVolume& volume, const VolumeProbe& probe, const glm::vec3& direction);

// Irradiance at x for the normal n (unit), blended as above. `use_visibility` false leaves the visibility
// weight out (for comparison).
glm::dvec3 volume_irradiance(const ProbeVolume& volume, const glm::vec3& x, const glm::vec3& n,
                             bool use_visibility = true);

// The blend of probes without visibility that kiln view uses for node-only bakes: the `count` nearest valid
// probes of the volume by inverse squared distance to x (for comparison with volume_irradiance).
glm::dvec3 nearest_probes_irradiance(const ProbeVolume& volume, const glm::vec3& x, const glm::vec3& n, int count = 4);

}  // namespace kiln::probes
