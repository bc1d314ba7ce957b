#include "chaintune/io/words.h"

#include <cstdio>

namespace chaintune::io {

std::string settling_words(const std::optional<double>& t, int digits, std::string_view unit) {
  if (!t) return "not settled";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, *t);
  return std::string(b).append(unit);
}

}  // namespace chaintune::io
