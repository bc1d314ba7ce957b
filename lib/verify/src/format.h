#pragma once
// Number formatting for the checks' one-line details (internal to the verify module).

#include <cstdio>
#include <string>
#include <vector>

namespace chaintune::verify::detail {

// "(a, b, c)" with %.6g each.
inline std::string list(const std::vector<double>& v) {
  std::string s = "(";
  char b[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%.6g", i ? ", " : "", v[i]);
    s += b;
  }
  return s + ")";
}

// printf-style with up to four doubles.
inline std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

}  // namespace chaintune::verify::detail
