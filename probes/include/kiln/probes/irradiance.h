// kiln/probes/irradiance.h — irradiance cube maps, E(n) = ∫ L(ω) max(0, n·ω) dω per texel.
#pragma once

#include "kiln/probes/cubemap.h"
#include "kiln/probes/environment.h"
#include "kiln/probes/sh.h"

namespace kiln::probes {

// From SH9 (Ramamoorthi & Hanrahan 2001): cheap, band-limited, rings under bright suns.
CubeMap irradiance_cube_sh(const SH9& sh, int size);

// By cosine-weighted Monte Carlo (the textbook method): with pdf cosθ/π the estimator is (π/N) Σ L(ω_k).
// Directions are a Hammersley set, turned per texel by a fixed hash, so the result is deterministic.
CubeMap irradiance_cube_mc(const EquirectMap& map, int size, int samples);

// The brute-force reference: Σ over every map texel of L · max(0, n·ω) · Ω (exact solid angles).
glm::dvec3 irradiance_brute_force(const EquirectMap& map, const glm::dvec3& n);

}  // namespace kiln::probes
