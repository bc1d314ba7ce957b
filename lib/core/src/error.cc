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

std::string escape_control(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out;
}

InputError::InputError(SourceLocation where, const std::string& expected, const std::string& got)
    : std::runtime_error(
          escape_control(format_location(where) + "expected " + expected + ", got " + got)),
      where_(std::move(where)),
      expected_(expected),
      got_(got),
      structured_(true) {}

InputError InputError::located(const std::string& file) const {
  if (!(where_.file.empty() || where_.file == "<study>")) return *this;
  if (!structured_) {  // a sentence: it already says where; the file is kept for a program to read
    InputError e(*this);
    e.where_.file = file;
    return e;
  }
  SourceLocation w = where_;
  w.file = file;
  return InputError(w, expected_, got_);
}

InputError::InputError(const std::string& message) : std::runtime_error(escape_control(message)) {}

InputError InputError::relocated(SourceLocation where) const {
  if (!structured_) return InputError::at(std::move(where), what());
  return InputError(std::move(where), expected_, got_);
}

InputError InputError::at(SourceLocation where, const std::string& message) {
  InputError e(message);
  e.where_ = std::move(where);
  return e;
}

InputError InputError::prefixed(const std::string& context) const {
  InputError e(context + ": " + what());
  e.where_ = where_;
  return e;
}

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
