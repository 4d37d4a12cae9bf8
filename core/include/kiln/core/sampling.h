// kiln/core/sampling.h — deterministic low-discrepancy sample points, shared by the integrators.
//
// radical_inverse gives Hammersley sets; Sampler2D gives, for one pixel/texel and one pair of dimensions,
// the first two dimensions of the Sobol sequence (a (0,2)-sequence in base 2) in an Owen-scrambled order
// (Burley 2020, "Practical Hash-based Owen Scrambling"; the scrambling hash is Laine & Karras 2011's
// nested-uniform permutation) with a random digital shift of the values. Each (seed, stream, dimension
// pair) gets its own scramble, so points are decorrelated across texels and bounces, while any prefix of
// 2^k samples keeps its stratification. Everything is a pure function of its arguments: bakes
// are the same whatever the thread count or the order in which texels are processed.
#pragma once

#include <cstdint>

namespace kiln::sampling {

inline std::uint32_t reverse_bits(std::uint32_t bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return bits;
}

// Van der Corput's radical inverse in base 2: with (i + 0.5)/N it makes a Hammersley set.
inline double radical_inverse(std::uint32_t bits) { return double(reverse_bits(bits)) * 2.3283064365386963e-10; }

// The second Sobol dimension (direction numbers v_k = 2^31 >> k, combined by v ^= v >> 1): bit k of the
// index contributes v_k, so the value is an XOR of one table entry per index byte. The reversed tables
// take the index with its bits reversed (bit j of the argument is bit 31 − j of the index).
namespace detail {
template <bool Reversed>
struct SobolBytes {
  std::uint32_t table[4][256];
  constexpr SobolBytes() : table{} {
    std::uint32_t v[32] = {};
    v[0] = 1u << 31;
    for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        std::uint32_t r = 0;
        for (int j = 0; j < 8; ++j)
          if (x & (1 << j)) r ^= v[Reversed ? 31 - (8 * b + j) : 8 * b + j];
        table[b][x] = r;
      }
  }
  std::uint32_t operator()(std::uint32_t i) const {
    return table[0][i & 255u] ^ table[1][(i >> 8) & 255u] ^ table[2][(i >> 16) & 255u] ^ table[3][i >> 24];
  }
};
inline constexpr SobolBytes<false> kSobolBytes{};
inline constexpr SobolBytes<true> kSobolReversedBytes{};
}  // namespace detail

inline std::uint32_t sobol_dimension1(std::uint32_t index) { return detail::kSobolBytes(index); }
// sobol_dimension1(reverse_bits(r)) without reversing.
inline std::uint32_t sobol_dimension1_of_reversed(std::uint32_t reversed_index) {
  return detail::kSobolReversedBytes(reversed_index);
}

// A 32-bit integer hash with good avalanche (Chris Wellons' "lowbias32").
inline std::uint32_t hash(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
inline std::uint32_t hash_combine(std::uint32_t seed, std::uint32_t value) {
  return hash(seed ^ (value + 0x9e3779b9u + (seed << 6) + (seed >> 2)));
}

// Laine & Karras' permutation: on the bit-reversed value it acts as a nested uniform (Owen) scramble.
inline std::uint32_t laine_karras_permutation(std::uint32_t x, std::uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}
inline std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

inline float to_unit_float(std::uint32_t bits) {
  // 24 bits so that the result is strictly below 1 in float.
  return float(bits >> 8) * (1.0f / 16777216.0f);
}

struct Point2 {
  float x, y;
};

// Scrambled Sobol points for one stream (a texel) and one dimension pair (a bounce, a light choice, ...).
// The sample order is Owen-scrambled (which maps every aligned block of 2^k indices onto another, so any
// prefix of 2^k samples is still a (0, k, 2)-net, and decorrelates the pairs: a linear scramble would make
// one pair's points an XOR of another's); the values get a random digital shift, which keeps the nets.
class Sampler2D {
 public:
  Sampler2D(std::uint32_t seed, std::uint32_t stream, std::uint32_t dimension_pair)
      : seed_(hash_combine(hash_combine(hash(seed), stream), dimension_pair)),
        shift_x_(hash(seed_ ^ 0xa511e9b3u)),
        shift_y_(hash(seed_ ^ 0x63d83595u)) {}

  // The scrambled index is i = owen_scramble(index) = reverse_bits(p) with p the permuted reversed index;
  // dimension 0 of i is reverse_bits(i) = p, and dimension 1 reads p's bits directly: one bit reversal per
  // point instead of three.
  Point2 operator()(std::uint32_t index) const {
    const std::uint32_t p = laine_karras_permutation(reverse_bits(index), seed_);
    return {to_unit_float(p ^ shift_x_), to_unit_float(sobol_dimension1_of_reversed(p) ^ shift_y_)};
  }

 private:
  std::uint32_t seed_, shift_x_, shift_y_;
};

}  // namespace kiln::sampling
