// Private to kiln::probes: low-discrepancy sample points shared by the integrators.
#pragma once

#include <cstdint>

namespace kiln::probes::detail {

// Van der Corput's radical inverse in base 2: with (i + 0.5)/N it makes a Hammersley set.
inline double radical_inverse(std::uint32_t bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return double(bits) * 2.3283064365386963e-10;
}

}  // namespace kiln::probes::detail
