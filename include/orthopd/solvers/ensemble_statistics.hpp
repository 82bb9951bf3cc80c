#pragma once
// The statistics of one metric over the seeds of an ensemble (ensemble.hpp): each seed gives
// a value, or none when the event never happened in it (a crack that never reached the
// edge: metrics.json's null). The moments are over the seeds in which it happened.

#include <cstddef>
#include <optional>
#include <vector>

namespace orthopd {

struct SeedStatistics {
  std::size_t seeds = 0;         // seeds in the ensemble
  std::size_t n = 0;             // of which the event happened in
  double never_share = 0;        // (seeds - n) / seeds
  std::optional<double> mean;    // none when n = 0
  std::optional<double> sd;      // sample standard deviation (n - 1); none when n < 2
  std::optional<double> median;  // mean of the two middle values for an even n
  std::optional<double> min, max;
  // 95 % interval of the mean, mean -+ t(0.975, n - 1) sd / sqrt(n) (Student t); none when
  // n < 2, where one value says nothing of the spread.
  std::optional<double> ci95_low, ci95_high;
};

SeedStatistics seed_statistics(const std::vector<std::optional<double>>& values);

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double student_t_975(std::size_t dof);

}  // namespace orthopd
