#pragma once
// Words for the numbers every report shows the same way.

#include <optional>
#include <string>
#include <string_view>

namespace chaintune::io {

// A settling time as "1.234 s" (`digits` decimals, then `unit`), or "not settled" when there is
// none: a run that did not settle is never given a number.
[[nodiscard]] std::string settling_words(const std::optional<double>& t, int digits = 3, std::string_view unit = " s");

}  // namespace chaintune::io
