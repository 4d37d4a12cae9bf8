// kiln/probes/sh.h — order-2 (nine-coefficient) real spherical harmonics of incident radiance.
//
// Basis and order as docs/formats.md "Units and conventions": Y00 = 0.282095; Y1-1 = 0.488603 y; Y10 = 0.488603 z; Y11
// = 0.488603 x; Y2-2 = 1.092548 xy; Y2-1 = 1.092548 yz; Y20 = 0.315392 (3z² − 1); Y21 = 1.092548 xz; Y22 = 0.546274 (x²
// − y²). Irradiance is the convolution with the clamped cosine (Ramamoorthi & Hanrahan 2001): E(n) = Σ Â_l c_lm
// Y_lm(n), Â₀ = π, Â₁ = 2π/3, Â₂ = π/4.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "kiln/probes/environment.h"

namespace kiln::probes {

struct SH9 {
  std::array<glm::dvec3, 9> c{};  // RGB coefficient per basis function, in the order above
};

std::array<double, 9> sh_basis(const glm::dvec3& d);  // d unit

// c_lm = Σ_texels L(ω) Y_lm(ω) Ω_texel with each texel's exact solid angle: a constant map of radiance
// L gives c00 = 4π · 0.282095 · L = 2√π L and irradiance π L everywhere.
SH9 project(const EquirectMap& map);

// The projection of a single direction carrying Φ (radiance × solid angle): c_lm = Φ Y_lm(d).
SH9 project_delta(const glm::dvec3& d, const glm::dvec3& phi);

// Irradiance from the stored radiance coefficients.
glm::dvec3 irradiance(const SH9& sh, const glm::dvec3& n);

// The ringing figure: the minimum over the sphere of the reconstructed irradiance's luminance
// (Rec. 709 weights), sampled on a fine grid; negative means a bright source rang.
double min_irradiance_luminance(const SH9& sh);

// Windowing against ringing (Sloan 2017, "Deringing Spherical Harmonics"): band l scaled by
// 1 / (1 + λ (l (l + 1))²). λ = 0 leaves the coefficients as they are.
SH9 window(const SH9& sh, double lambda);

// The smallest λ (by bisection, to 1e-3 relative) whose windowed irradiance is nowhere negative, i.e. the
// least blur that removes the ringing of a bright small source; 0 when there is no ringing.
double deringing_lambda(const SH9& sh);

}  // namespace kiln::probes
