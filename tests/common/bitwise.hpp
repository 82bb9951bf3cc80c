#pragma once
// What the tests that compare two builds or two runs bit for bit share: a comparison of
// double arrays by their bytes (NaN payloads and signed zeros included) and a scoped
// OpenMP thread count.
#include <cstring>
#include <span>

#include <omp.h>

namespace orthopd::test_support {

inline bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Sets the OpenMP thread count for its scope.
class ThreadCount {
 public:
  explicit ThreadCount(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved_); }

 private:
  int saved_;
};

}  // namespace orthopd::test_support
