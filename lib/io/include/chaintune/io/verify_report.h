#pragma once
// verify.json (INTERFACE.md schema) and verify.md, a table a person can read in a minute.

#include <nlohmann/json.hpp>
#include <string>

#include "chaintune/verify/verifier.h"

namespace chaintune::io {

[[nodiscard]] nlohmann::json verify_json(const verify::Verification& v, const std::string& study_path);
[[nodiscard]] std::string verify_markdown(const verify::Verification& v, const std::string& study_path);
// The verdict and the failing checks, for the terminal.
[[nodiscard]] std::string verify_text(const verify::Verification& v);

}  // namespace chaintune::io
