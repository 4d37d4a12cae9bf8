// kiln/probes/specular.h — pre-convolved specular cube maps for the split-sum approximation.
//
// Level k of the chain holds the radiance cube convolved with GGX at perceptual roughness k/(K − 1)
// (α = roughness²) under the N = V = R assumption (Karis 2013, "Real Shading in Unreal Engine 4"):
//   prefiltered(n) = ∫ L(l) D(h) (n·l) dl / ∫ D(h) (n·l) dl,  h = normalize(n + l), n·l > 0,
// which is what importance sampling h from D with Karis's n·l weighting converges to. Level 0 is the mirror
// image (the source itself). With filtered importance sampling (Křivánek & Colbert 2008) each sample reads
// the source mip whose texels cover the sample's solid angle, Ω_s = 1/(N·pdf), pdf = D(h)/4 at n = v:
//   lod = ½ log2(Ω_s / Ω_texel) + 1,
// so few samples give a smooth result. That blur would spread a small bright sun over the mip its samples
// read, so the samples see the map clamped to a threshold (16× its mean luminance, raised so that at most
// 256 texels exceed it) and the texels above it are summed exactly, each with its own D(h) (n·l) Ω,
// normalized by the lobe's ∫ D (n·l) dl.
#pragma once

#include <vector>

#include "kiln/probes/cubemap.h"

namespace kiln::probes {

struct SpecularOptions {
  int levels = 0;        // roughness levels K (≥ 2); 0: from the base size, down to 8 texels a face, at most 8
  int samples = 1024;    // GGX samples per texel (Filament cmgen's default is 1024)
  bool filtered = true;  // filtered importance sampling (source mip by the sample's pdf); false: mip 0 only
};

// The mip chain of a cube: level m has size max(1, size >> m), each texel the mean of the four below it.
std::vector<CubeMap> cube_mips(const CubeMap& cube);

// The K levels; level k has size max(1, base.size >> k). Rows of each level run in parallel with TBB.
std::vector<CubeMap> prefilter_specular(const CubeMap& radiance, const SpecularOptions& options = {});

// The number of levels SpecularOptions::levels = 0 picks for a base size.
int default_specular_levels(int base_size);

// Trilinear lookup in a mip chain: bilinear inside a face (clamped at its edges), linear between levels.
glm::vec3 sample_mips(const std::vector<CubeMap>& mips, const glm::vec3& direction, float lod);

// The brute-force reference: the defining ratio above summed over every texel of `radiance` (exact
// solid angles). Slow; for tests and benchmarks.
glm::dvec3 specular_brute_force(const CubeMap& radiance, const glm::dvec3& n, double roughness);

}  // namespace kiln::probes
