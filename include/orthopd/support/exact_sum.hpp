#pragma once
// The exact sum of doubles, in any order (docs/model.md section 20): every double is an
// integer multiple of 2^-1074, so a long enough integer adds them without rounding, and
// the one rounding, to the nearest double, comes at the end. Threads and MPI ranks each
// add their own points and the integers are added, which gives the bits of one process
// whatever the split, the thread count or the storage order, with no per-point values to
// gather (a Kulisch accumulator: Kulisch and Miranker, "Computer Arithmetic in Theory and
// Practice", 1981; Neal, "Fast exact summation using small and large superaccumulators",
// 2015).

#include <array>
#include <bit>
#include <cstdint>
#include <span>

namespace orthopd {

class ExactSum {
 public:
  // Digits of 32 bits held in int64: 2^-1074 (the smallest subnormal) up past 2^1024
  // (the largest double's top bit, plus room for carries from adding many).
  static constexpr int digit_bits = 32;
  static constexpr int digits = 67;
  // The digits and three counters of values that are not finite (NaN, +inf, -inf): what an
  // MPI reduction adds (Communicator::sum).
  static constexpr int words = digits + 3;

  void add(double value) {
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(value);
    const int exponent = int((bits >> 52) & 0x7ff);
    if (exponent == 0x7ff) return add_non_finite(bits);
    // value = mantissa * 2^(position - 1074), position in [0, 2045]: its 53 bits shifted to
    // their place in the digits d, d + 1 and d + 2.
    const std::uint64_t mantissa = (bits & fraction_mask) | (exponent ? implicit_bit : 0);
    const int position = exponent ? exponent - 1 : 0;
    const int d = position / digit_bits, r = position % digit_bits;
    const std::uint64_t shifted = mantissa << r;  // its low 64 bits
    // Each digit takes less than 2^32 per value: 2^31 values fit before a carry is needed.
    const std::int64_t sign = -std::int64_t(bits >> 63);  // 0 or -1: x ^ sign - sign is +-x
    words_[d] += (std::int64_t(shifted & digit_mask) ^ sign) - sign;
    words_[d + 1] += (std::int64_t(shifted >> 32) ^ sign) - sign;
    words_[d + 2] += (std::int64_t((mantissa >> 32) >> (32 - r)) ^ sign) - sign;
    if (++unnormalized_ == normalize_every) normalize();
  }

  ExactSum& operator+=(const ExactSum& other);

  // The sum rounded once to the nearest double (ties to even), as if every value had been
  // added exactly: NaN if any value was NaN or the values held both infinities, else the
  // infinity they held; a finite sum too large for a double is an infinity.
  double value() const;

  // Carries each digit's excess into the next, so that every digit but the top one lies
  // in [0, 2^32): after this, up to 2^31 accumulators can be added digit by digit.
  void normalize();

  std::int64_t* data() { return words_.data(); }
  const std::int64_t* data() const { return words_.data(); }

 private:
  void add_non_finite(std::uint64_t bits);

  static constexpr std::uint64_t fraction_mask = (std::uint64_t(1) << 52) - 1;
  static constexpr std::uint64_t implicit_bit = std::uint64_t(1) << 52;
  static constexpr std::uint64_t digit_mask = (std::uint64_t(1) << 32) - 1;
  static constexpr std::int64_t normalize_every = std::int64_t(1) << 30;
  static constexpr int nan_count = digits, positive_inf = digits + 1, negative_inf = digits + 2;

  std::array<std::int64_t, words> words_{};
  std::int64_t unnormalized_ = 0;  // values added since the last normalize()
};

// The exact sum of term(i) over i in [begin, end), on every thread (the same bits on any
// number). An add costs about 2.4 ns, 9x a double's: its bits taken apart and three digits
// added, bound by the instructions (docs/performance.md, "Sampling").
template <class Term>
ExactSum exact_sum_of(std::int64_t begin, std::int64_t end, Term&& term) {
  ExactSum total;
#pragma omp parallel
  {
    ExactSum mine;
#pragma omp for schedule(static) nowait
    for (std::int64_t i = begin; i < end; ++i) mine.add(term(i));
#pragma omp critical(orthopd_exact_sum)
    total += mine;  // exact: the threads' order does not matter
  }
  return total;
}

// The exact sum of values.
inline ExactSum exact_sum(std::span<const double> values) {
  return exact_sum_of(0, std::int64_t(values.size()), [&](std::int64_t i) { return values[std::size_t(i)]; });
}

}  // namespace orthopd
