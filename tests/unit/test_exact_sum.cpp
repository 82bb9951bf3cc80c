// The exact sum (exact_sum.hpp): the correctly rounded sum of its values, whatever their
// order, their split into parts or their range, checked against known sums and against an
// independent exact method (Shewchuk's partials, the algorithm of Python's math.fsum).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <random>
#include <vector>

#include "orthopd/support/exact_sum.hpp"

using namespace orthopd;

namespace {

double exact(const std::vector<double>& values) {
  ExactSum s;
  for (double v : values) s.add(v);
  return s.value();
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Shewchuk's non-overlapping partials, rounded once at the end as math.fsum does (its
// "half-way" correction included): finite values whose sum and partial sums stay finite.
double fsum(const std::vector<double>& values) {
  std::vector<double> partials;
  for (double x : values) {
    std::size_t i = 0;
    for (double y : partials) {
      if (std::abs(x) < std::abs(y)) std::swap(x, y);
      const double hi = x + y, lo = y - (hi - x);
      if (lo != 0.0) partials[i++] = lo;
      x = hi;
    }
    partials.resize(i);
    partials.push_back(x);
  }
  if (partials.empty()) return 0.0;
  std::size_t n = partials.size() - 1;
  double hi = partials[n], lo = 0;
  while (n > 0) {
    const double x = hi, y = partials[--n];
    hi = x + y;
    lo = y - (hi - x);
    if (lo != 0.0) break;
  }
  if (n > 0 && ((lo < 0 && partials[n - 1] < 0) || (lo > 0 && partials[n - 1] > 0))) {
    const double y = lo * 2, x = hi + y;
    if (y == x - hi) hi = x;
  }
  return hi;
}

std::vector<double> random_values(std::mt19937_64& rng, std::size_t n, int min_exp, int max_exp) {
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(min_exp, max_exp);
  std::vector<double> v(n);
  for (double& x : v) x = std::ldexp(mantissa(rng), exponent(rng));
  return v;
}

}  // namespace

TEST(ExactSum, KnownSums) {
  EXPECT_EQ(exact({}), 0.0);
  EXPECT_EQ(exact({1e300, 1.0, -1e300}), 1.0);
  // Ten times 0.1 is 1 + 5.6e-17 exactly, which rounds to 1; adding in turn gives 1 - 1.1e-16.
  EXPECT_EQ(exact(std::vector<double>(10, 0.1)), 1.0);
  // A tie goes to the even mantissa; anything past it rounds up.
  EXPECT_EQ(exact({1.0, std::ldexp(1.0, -53)}), 1.0);
  EXPECT_EQ(exact({1.0, std::ldexp(1.0, -53), std::ldexp(1.0, -200)}), 1.0 + std::ldexp(1.0, -52));
  EXPECT_EQ(exact({1.0 + std::ldexp(1.0, -52), std::ldexp(1.0, -53)}), 1.0 + std::ldexp(1.0, -51));
  EXPECT_EQ(exact({-1.0, -std::ldexp(1.0, -53), -std::ldexp(1.0, -200)}), -1.0 - std::ldexp(1.0, -52));
  // Subnormals are exact, and so is cancellation down to them.
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(exact({tiny, tiny, tiny}), 3 * tiny);
  EXPECT_EQ(exact({DBL_MIN, -DBL_MIN + tiny}), tiny);
  EXPECT_EQ(exact({2.0, -1.0, -1.0}), 0.0);
}

TEST(ExactSum, RangeAndNonFiniteValues) {
  EXPECT_EQ(exact({DBL_MAX, DBL_MAX, -DBL_MAX}), DBL_MAX);  // the middle sum needs no double
  EXPECT_EQ(exact({DBL_MAX, DBL_MAX}), INFINITY);
  EXPECT_EQ(exact({-DBL_MAX, -DBL_MAX}), -INFINITY);
  // Just below the halfway point to 2^1024 still rounds to DBL_MAX.
  EXPECT_EQ(exact({DBL_MAX, std::ldexp(1.0, 969)}), DBL_MAX);
  EXPECT_EQ(exact({DBL_MAX, std::ldexp(1.0, 970)}), INFINITY);
  EXPECT_EQ(exact({1.0, INFINITY}), INFINITY);
  EXPECT_EQ(exact({1.0, -INFINITY, -INFINITY}), -INFINITY);
  EXPECT_TRUE(std::isnan(exact({INFINITY, -INFINITY})));
  EXPECT_TRUE(std::isnan(exact({1.0, NAN, 2.0})));
}

TEST(ExactSum, MatchesAnIndependentExactMethod) {
  std::mt19937_64 rng(20261222);
  for (const auto& [lo, hi] : {std::pair{-3, 3}, {-60, 60}, {-1074, -1000}, {-600, 600}, {900, 1010}}) {
    for (int trial = 0; trial < 50; ++trial) {
      const std::vector<double> v = random_values(rng, 1 + std::size_t(trial) * 37, lo, hi);
      const double want = fsum(v);
      if (!std::isfinite(want)) continue;
      EXPECT_TRUE(same_bits(exact(v), want)) << "exponents " << lo << ".." << hi << ", " << v.size() << " values";
    }
  }
}

TEST(ExactSum, AnyOrderAndAnySplitGiveTheSameBits) {
  std::mt19937_64 rng(7);
  std::vector<double> v = random_values(rng, 5000, -40, 40);
  const double want = exact(v);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(v.begin(), v.end(), rng);
    EXPECT_TRUE(same_bits(exact(v), want));
    // Split into parts summed apart and merged, as threads and ranks do.
    ExactSum parts[3];
    for (std::size_t i = 0; i < v.size(); ++i) parts[(i * 7 + std::size_t(trial)) % 3].add(v[i]);
    parts[1].normalize();
    parts[0] += parts[1];
    parts[0] += parts[2];
    EXPECT_TRUE(same_bits(parts[0].value(), want));
  }
}

TEST(ExactSum, NormalisedDigitsAddAsIntegers) {
  // What Communicator::sum does over MPI ranks: normalise, add word by word, normalise.
  std::mt19937_64 rng(11);
  const std::vector<double> a = random_values(rng, 300, -20, 20), b = random_values(rng, 300, -20, 20);
  ExactSum sa, sb, all;
  for (double x : a) sa.add(x), all.add(x);
  for (double x : b) sb.add(x), all.add(x);
  sa.normalize();
  sb.normalize();
  for (int w = 0; w < ExactSum::words; ++w) sa.data()[w] += sb.data()[w];
  sa.normalize();
  EXPECT_TRUE(same_bits(sa.value(), all.value()));
}
