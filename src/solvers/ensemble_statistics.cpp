#include "orthopd/solvers/ensemble_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <boost/math/distributions/students_t.hpp>

namespace orthopd {

double student_t_975(std::size_t dof) {
  return boost::math::quantile(boost::math::students_t_distribution<double>(double(dof)), 0.975);
}

namespace {

double median_of_sorted(const std::vector<double>& v) {
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

SeedStatistics seed_statistics(const std::vector<std::optional<double>>& values) {
  SeedStatistics s;
  s.seeds = values.size();
  std::vector<double> v;
  for (const std::optional<double>& x : values)
    if (x) v.push_back(*x);
  s.n = v.size();
  s.never_share = s.seeds ? double(s.seeds - s.n) / double(s.seeds) : 0.0;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const double n = double(v.size());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  s.mean = mean;
  s.median = median_of_sorted(v);
  s.min = v.front();
  s.max = v.back();
  if (v.size() < 2) return s;
  double squares = 0;
  for (double x : v) squares += (x - mean) * (x - mean);
  const double sd = std::sqrt(squares / (n - 1));
  const double half = student_t_975(v.size() - 1) * sd / std::sqrt(n);
  s.sd = sd;
  s.ci95_low = mean - half;
  s.ci95_high = mean + half;
  return s;
}

}  // namespace orthopd
