#include "chaintune/core/error.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace chaintune {
namespace {

std::string format_location(const SourceLocation& w) {
  std::string s;
  s.append(w.file.empty() ? std::string_view("<study>") : std::string_view(w.file));
  if (w.line > 0) s.append(":").append(std::to_string(w.line));
  s.append(": ");
  if (!w.key_path.empty()) s.append(w.key_path).append(": ");
  return s;
}

}  // namespace

InputError::InputError(SourceLocation where, const std::string& expected, const std::string& got)
    : std::runtime_error(format_location(where) + "expected " + expected + ", got " + got),
      where_(std::move(where)) {}

InputError::InputError(const std::string& message) : std::runtime_error(message) {}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

}  // namespace chaintune
