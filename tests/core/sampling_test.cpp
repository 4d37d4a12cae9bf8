// kiln/core/sampling.h: the Sobol byte tables agree with the direction-number definition, and scrambled
// points keep the (0, k, 2)-net property of every prefix of 2^k samples.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "kiln/core/sampling.h"

namespace kiln::sampling {
namespace {

std::uint32_t sobol1_reference(std::uint32_t index) {
  std::uint32_t r = 0;
  for (std::uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1)
    if (index & 1u) r ^= v;
  return r;
}

TEST(Sampling, SobolTablesMatchTheDirectionNumbers) {
  for (std::uint32_t i = 0; i < 100000; ++i) ASSERT_EQ(sobol_dimension1(i), sobol1_reference(i)) << i;
  for (std::uint32_t i : {0xFFFFFFFFu, 0x80000000u, 0x12345678u, 0xDEADBEEFu})
    EXPECT_EQ(sobol_dimension1(i), sobol1_reference(i)) << i;
}

TEST(Sampling, ReversedIndexTableIsTheSobolDimensionOfTheReversedBits) {
  for (std::uint32_t i = 0; i < 100000; ++i)
    ASSERT_EQ(sobol_dimension1_of_reversed(reverse_bits(i)), sobol1_reference(i)) << i;
  for (std::uint32_t i : {0xFFFFFFFFu, 0x80000000u, 0x12345678u, 0xDEADBEEFu})
    EXPECT_EQ(sobol_dimension1_of_reversed(reverse_bits(i)), sobol1_reference(i)) << i;
}

// Sampler2D is the Owen-scrambled index's two Sobol dimensions, each with its digital shift (the
// definition, written out the long way).
TEST(Sampling, SamplerIsTheScrambledSobolPointWithItsShifts) {
  const std::uint32_t seed = 7, stream = 1234, pair = 3;
  const Sampler2D s(seed, stream, pair);
  const std::uint32_t scramble = hash_combine(hash_combine(hash(seed), stream), pair);
  const std::uint32_t shift_x = hash(scramble ^ 0xa511e9b3u), shift_y = hash(scramble ^ 0x63d83595u);
  for (std::uint32_t index = 0; index < 5000; ++index) {
    const std::uint32_t i = owen_scramble(index, scramble);
    const Point2 p = s(index);
    ASSERT_EQ(p.x, to_unit_float(reverse_bits(i) ^ shift_x)) << index;
    ASSERT_EQ(p.y, to_unit_float(sobol1_reference(i) ^ shift_y)) << index;
  }
}

// Every elementary interval of area 1/n (2^a × 2^b cells, a + b = log2 n) holds exactly one point.
bool is_net(const Sampler2D& s, int log2n) {
  const std::uint32_t n = 1u << log2n;
  for (int a = 0; a <= log2n; ++a) {
    const int b = log2n - a;
    std::set<std::uint32_t> cells;
    for (std::uint32_t i = 0; i < n; ++i) {
      const Point2 p = s(i);
      if (!(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f)) return false;
      const std::uint32_t cx = std::uint32_t(p.x * float(1u << a)), cy = std::uint32_t(p.y * float(1u << b));
      cells.insert((cx << 16) | cy);
    }
    if (cells.size() != n) return false;
  }
  return true;
}

TEST(Sampling, EveryPrefixOfScrambledSobolPointsIsANet) {
  for (std::uint32_t stream : {0u, 1u, 77u, 123456u})
    for (std::uint32_t pair : {0u, 3u, 64u})
      for (int k : {2, 4, 6, 8})
        EXPECT_TRUE(is_net(Sampler2D(5, stream, pair), k)) << stream << " " << pair << " " << k;
}

TEST(Sampling, StreamsAndPairsAreDecorrelated) {
  // Two pairs of one stream: the points at the same index must not be a fixed function of each other;
  // their correlation over many samples is near zero.
  const Sampler2D a(1, 9, 0), b(1, 9, 1);
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  const int n = 4096;
  for (int i = 0; i < n; ++i) {
    const double x = a(i).x, y = b(i).x;
    sx += x, sy += y, sxy += x * y, sxx += x * x, syy += y * y;
  }
  const double cov = sxy / n - (sx / n) * (sy / n);
  const double corr = cov / std::sqrt((sxx / n - sx * sx / n / n) * (syy / n - sy * sy / n / n));
  EXPECT_LT(std::fabs(corr), 0.05);
}

TEST(Sampling, SameArgumentsSamePoints) {
  EXPECT_EQ(Sampler2D(3, 4, 5)(17).x, Sampler2D(3, 4, 5)(17).x);
  EXPECT_NE(Sampler2D(3, 4, 5)(17).x, Sampler2D(4, 4, 5)(17).x);
}

}  // namespace
}  // namespace kiln::sampling
