// kiln/bake/probe_capture.h — light probes captured inside a baked scene ("virtual light probes").
//
// At each probe point a radiance cube is traced: at a surface hit, the emitter's radiance plus the baked
// lightmap's irradiance × albedo/π (so probes see the light the lightmaps hold; instances without a
// lightmap get the direct light estimated there), the environment at a miss. A probe whose rays see
// mostly back faces lies inside geometry: it moves to just in front of the nearest back face it saw, or
// is marked invalid when that does not free it. With a visibility distance each probe also keeps the
// moments of the distance to the first surface (kiln/probes/volume.h), which stop probe light leaking
// through walls. kiln::probes turns the cubes into SH9, irradiance and specular files.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/atlas/atlas.h"
#include "kiln/bake/bake.h"
#include "kiln/core/result.h"
#include "kiln/probes/cubemap.h"
#include "kiln/scene/scene.h"

namespace kiln::bake {

struct ProbePoint {
  glm::vec3 position{0.0f};
  std::string name;         // the node's name for user probes; "grid x,y,z" for grid probes
  bool reflection = false;  // a reflection probe (extras.kiln.reflection_probe)
};

// NX × NY × NZ probes at the cell centres of the scene's bounds, x fastest.
std::vector<ProbePoint> probe_grid(const scene::Scene& scene, glm::ivec3 counts);
// The scene's probe nodes (extras.kiln.probe / reflection_probe).
std::vector<ProbePoint> probe_nodes(const scene::Scene& scene);

struct ProbeCaptureOptions {
  int cube_size = 32;         // face size of each captured radiance cube
  int samples_per_texel = 4;  // jittered rays per cube texel
  int validity_rays = 128;    // uniform over the sphere
  float backface_fraction = 0.5f;
  // Visibility (kiln/probes/volume.h): distance moments over an octahedral map of this many texels a side,
  // from jittered rays per texel; misses and farther hits count visibility_distance. 0: none.
  float visibility_distance = 0.0f;
  int visibility_size = 16;
  int visibility_rays = 16;
};

struct CapturedProbe {
  ProbePoint point;
  glm::vec3 position{0.0f};  // where it was captured (moved out of geometry when `moved`)
  bool valid = true;
  bool moved = false;
  probes::CubeMap radiance;  // empty for an invalid probe
  // With ProbeCaptureOptions::visibility_distance: (mean, mean²) of the distance to the first surface per
  // octahedral texel (visibility_size², row-major in u, v); empty otherwise and for an invalid probe.
  std::vector<glm::vec2> moments;
};

// `lightmaps` must be the bake of `atlas` (mesh m = scene instance instance_of_mesh[m]); `options` the
// bake's (environment, sky, seed, threads). Progress stage "probes: capture".
Result<std::vector<CapturedProbe>> capture_probes(const scene::Scene& scene, const atlas::Atlas& atlas,
                                                  std::span<const std::size_t> instance_of_mesh,
                                                  const Lightmaps& lightmaps, const BakeOptions& options,
                                                  std::span<const ProbePoint> points,
                                                  const ProbeCaptureOptions& capture = {});

}  // namespace kiln::bake
