#pragma once
// Text of scene values, shared by the scene reader's messages, the --set overrides and the
// resolved-scene writer: numbers in their shortest exact form, strings as TOML basic strings.

#include <charconv>
#include <cstdio>
#include <string>
#include <string_view>

#include "orthopd/scene/scene.hpp"

namespace orthopd::detail {

// Shortest text that reads back as the same double ("8.6e+09", "0.02", "nan").
inline std::string fmt(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

inline std::string fmt(const Vec2& p) {
  std::string out = "[";  // appends, not "[" + temporary: that trips GCC 12's -Wrestrict
  out += fmt(p[0]);
  out += ", ";
  out += fmt(p[1]);
  return out + "]";
}

// A TOML basic string; also used to quote string values in messages.
inline std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

}  // namespace orthopd::detail
