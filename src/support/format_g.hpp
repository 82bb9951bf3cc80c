#pragma once
// Numbers for messages: `format_g` as %g writes them, `precision` significant digits (6
// unless told); `format_count` a count as an integer, or with 3 significant digits and an
// exponent when it is too long to read at a glance ("1e+10", "1.6e+06").

#include <cmath>
#include <sstream>
#include <string>

namespace orthopd {

inline std::string format_g(double v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

inline std::string format_count(double n) {
  if (std::abs(n) < 1e6) return format_g(std::round(n), 7);
  return format_g(n, 3);
}

}  // namespace orthopd
