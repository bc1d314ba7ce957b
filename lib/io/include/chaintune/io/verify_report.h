#pragma once
// verify.json (docs/outputs.md) and the verification report (verify.md, and report.html of
// `chaintune report`), tables a person can read in a minute.

#include <nlohmann/json.hpp>
#include <string>

#include "chaintune/io/document.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::io {

[[nodiscard]] nlohmann::json verify_json(const verify::Verification& v, const std::string& study_path);
// The report, from verify.json (so that `chaintune report` redraws it from the file).
[[nodiscard]] Document verify_document(const nlohmann::json& verify_json);
[[nodiscard]] std::string verify_markdown(const verify::Verification& v, const std::string& study_path);
// The verdict and the failing checks, for the terminal.
[[nodiscard]] std::string verify_text(const verify::Verification& v);

}  // namespace chaintune::io
