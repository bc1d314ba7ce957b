#pragma once
// verify.json (docs/outputs.md) and the verification report (verify.md, and report.html of
// `chaintune report`), tables a person can read in a minute.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "chaintune/io/document.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::io {

// What verify.json holds: the checks, the verdict as written and each run's settling times.
struct VerifyFile {
  struct Run {
    std::string label;
    std::array<std::optional<double>, 2> settling;
    bool diverged = false;
  };
  std::string study;
  bool passed = false;  // the verdict as written ("pass")
  verify::Report report;
  std::vector<Run> runs;
};
// The file of a verification of `study_path`.
[[nodiscard]] VerifyFile verify_file(const verify::Verification& v, const std::string& study_path);

// verify.json, and back. The reader refuses (InputError naming the key) a file without checks,
// and one whose verdict its checks contradict.
[[nodiscard]] nlohmann::json verify_json(const VerifyFile& file);
[[nodiscard]] nlohmann::json verify_json(const verify::Verification& v, const std::string& study_path);
[[nodiscard]] std::string verify_json_text(const verify::Verification& v, const std::string& study_path);  // the file's text
[[nodiscard]] VerifyFile verify_from_json(const nlohmann::json& verify_json);
// verify.json of a folder, its errors naming the file and the key's path.
[[nodiscard]] VerifyFile read_verify_file(const std::string& path);

// The report.
[[nodiscard]] Document verify_document(const VerifyFile& file);
[[nodiscard]] std::string verify_markdown(const verify::Verification& v, const std::string& study_path);
// The verdict and the failing checks, for the terminal.
[[nodiscard]] std::string verify_text(const verify::Verification& v);
// A check as the reports name it: its id, and "[sub 2]" for a subsystem's.
[[nodiscard]] std::string check_name(const verify::Check& check);
// The verdict and the checks that decide it, in one line: "pass", or "fail (failing: id [sub 2], ...)".
[[nodiscard]] std::string verdict_line(const verify::Report& report);
[[nodiscard]] std::string verdict_line(const VerifyFile& file);

}  // namespace chaintune::io
