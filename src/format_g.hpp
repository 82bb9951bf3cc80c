#pragma once
// A number for a message, as %g writes it: `precision` significant digits (6 unless told).

#include <sstream>
#include <string>

namespace orthopd {

inline std::string format_g(double v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace orthopd
