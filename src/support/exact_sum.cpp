#include "orthopd/support/exact_sum.hpp"

#include <cmath>
#include <limits>

namespace orthopd {

void ExactSum::add_non_finite(std::uint64_t bits) {
  if (bits & fraction_mask) ++words_[nan_count];
  else ++words_[(bits >> 63) ? negative_inf : positive_inf];
}

void ExactSum::normalize() {
  for (int d = 0; d + 1 < digits; ++d) {
    const std::int64_t carry = words_[d] >> digit_bits;  // floor division: the digit ends in [0, 2^32)
    words_[d] -= carry * (std::int64_t(1) << digit_bits);
    words_[d + 1] += carry;
  }
  unnormalized_ = 0;
}

ExactSum& ExactSum::operator+=(const ExactSum& other) {
  ExactSum o = other;
  o.normalize();
  normalize();
  for (int w = 0; w < words; ++w) words_[w] += o.words_[w];
  normalize();
  return *this;
}

double ExactSum::value() const {
  const std::int64_t nan = words_[nan_count], plus = words_[positive_inf], minus = words_[negative_inf];
  if (nan || (plus && minus)) return std::numeric_limits<double>::quiet_NaN();
  if (plus || minus) return plus ? INFINITY : -INFINITY;

  ExactSum s = *this;
  s.normalize();
  std::array<std::int64_t, words>& w = s.words_;
  // Normalised, the sum is negative exactly when its top digit is: then its magnitude.
  const bool negative = w[digits - 1] < 0;
  if (negative) {
    for (int d = 0; d < digits; ++d) w[d] = -w[d];
    s.normalize();
  }
  int top = digits - 1;
  while (top >= 0 && w[top] == 0) --top;
  if (top < 0) return 0.0;
  // The top digit is worth 2^(32 top - 1074): from digit 66 on, 2^1038 or more.
  if (top == digits - 1) return negative ? -INFINITY : INFINITY;

  // The four top digits as one 128-bit integer whose bit 0 is worth 2^(32 (top - 3) - 1074),
  // at least 97 significant bits; the digits below it only say whether anything is left.
  unsigned __int128 window = 0;
  for (int d = top; d > top - 4; --d) window = (window << digit_bits) | std::uint64_t(d >= 0 ? w[d] : 0);
  bool sticky = false;
  for (int d = top - 4; d >= 0; --d) sticky = sticky || w[d] != 0;
  const int length = 96 + (64 - std::countl_zero(std::uint64_t(w[top])));
  int shift = length - 53;
  std::uint64_t mantissa = std::uint64_t(window >> shift);
  const unsigned __int128 rest = window & ((static_cast<unsigned __int128>(1) << shift) - 1);
  const unsigned __int128 half = static_cast<unsigned __int128>(1) << (shift - 1);
  // To nearest, ties to even.
  if (rest > half || (rest == half && (sticky || (mantissa & 1)))) ++mantissa;
  if (mantissa == (std::uint64_t(1) << 53)) {
    mantissa >>= 1;
    ++shift;
  }
  // Exact: a rounded 53-bit mantissa into the normal range, or, for a subnormal sum (fewer
  // than 53 bits above 2^-1074), the unrounded integer itself.
  const double magnitude = std::ldexp(double(mantissa), shift + digit_bits * (top - 3) - 1074);
  return negative ? -magnitude : magnitude;
}

}  // namespace orthopd
