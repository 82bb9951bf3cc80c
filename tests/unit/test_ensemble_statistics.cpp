// The statistics of an ensemble's metric over its seeds (ensemble_statistics.hpp), on
// numbers worked out by hand: the moments over the seeds in which the event happened, the
// share in which it never did, and no interval from one value.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "orthopd/solvers/ensemble_statistics.hpp"

using orthopd::seed_statistics;
using orthopd::SeedStatistics;
using orthopd::student_t_975;

namespace {

constexpr std::optional<double> never = std::nullopt;

}  // namespace

// Student's t at 0.975 from its tables (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.2).
TEST(EnsembleStatistics, StudentTQuantilesMatchTheTables) {
  EXPECT_NEAR(student_t_975(1), 12.706, 5e-4);
  EXPECT_NEAR(student_t_975(3), 3.182, 5e-4);
  EXPECT_NEAR(student_t_975(10), 2.228, 5e-4);
  EXPECT_NEAR(student_t_975(31), 2.040, 5e-4);
}

// 1, 2, 3, 4 and one seed in which it never happened: mean 2.5, sample variance 5/3,
// median 2.5, interval 2.5 -+ 3.1824 sqrt(5/3) / 2.
TEST(EnsembleStatistics, KnownNumbersWithASeedInWhichItNeverHappened) {
  const SeedStatistics s = seed_statistics({4.0, never, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.seeds, 5u);
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.never_share, 0.2);
  EXPECT_DOUBLE_EQ(*s.mean, 2.5);
  EXPECT_DOUBLE_EQ(*s.sd, std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(*s.median, 2.5);
  EXPECT_DOUBLE_EQ(*s.min, 1.0);
  EXPECT_DOUBLE_EQ(*s.max, 4.0);
  const double half = 3.182446305284263 * std::sqrt(5.0 / 3.0) / 2.0;
  EXPECT_NEAR(*s.ci95_low, 2.5 - half, 1e-12);
  EXPECT_NEAR(*s.ci95_high, 2.5 + half, 1e-12);
}

TEST(EnsembleStatistics, OddCountMedianIsTheMiddleValue) {
  const SeedStatistics s = seed_statistics({3.0, 10.0, 1.0});
  EXPECT_DOUBLE_EQ(*s.median, 3.0);
  EXPECT_DOUBLE_EQ(*s.mean, 14.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.never_share, 0.0);
}

// One value: its mean, median, min and max, but no spread and no interval.
TEST(EnsembleStatistics, OneValueGivesNoInterval) {
  const SeedStatistics s = seed_statistics({never, 7.5, never});
  EXPECT_EQ(s.n, 1u);
  EXPECT_DOUBLE_EQ(s.never_share, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(*s.mean, 7.5);
  EXPECT_DOUBLE_EQ(*s.median, 7.5);
  EXPECT_FALSE(s.sd);
  EXPECT_FALSE(s.ci95_low);
  EXPECT_FALSE(s.ci95_high);
}

TEST(EnsembleStatistics, NeverHappenedInAnySeed) {
  const SeedStatistics s = seed_statistics({never, never});
  EXPECT_EQ(s.n, 0u);
  EXPECT_DOUBLE_EQ(s.never_share, 1.0);
  EXPECT_FALSE(s.mean);
  EXPECT_FALSE(s.median);
  EXPECT_FALSE(s.min);
  EXPECT_FALSE(s.ci95_low);
}

TEST(EnsembleStatistics, EqualValuesHaveZeroSpreadAndAPointInterval) {
  const SeedStatistics s = seed_statistics({0.5, 0.5, 0.5});
  EXPECT_EQ(*s.sd, 0.0);
  EXPECT_EQ(*s.ci95_low, 0.5);
  EXPECT_EQ(*s.ci95_high, 0.5);
}
