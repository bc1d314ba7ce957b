#pragma once
// One verified condition: what was checked, where it comes from, and how it came out.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace chaintune::verify {

enum class Kind {
  kAPriori,      // from the study file alone
  kAPosteriori,  // on simulated runs of the study
  kEvidence,     // numerical evidence beyond the theorem (not proof)
  kPrinted,      // the paper's printed parameters against (7) and each other
};

enum class Status { kPass, kFail, kWarn, kInfo };

struct Check {
  Check() = default;
  Check(std::string id_, Kind kind_, std::optional<int> subsystem_, std::string source_)
      : id(std::move(id_)), kind(kind_), subsystem(subsystem_), source(std::move(source_)) {}

  std::string id;                  // e.g. "lemma4.k_range" (docs/outputs.md)
  Kind kind = Kind::kAPriori;
  std::optional<int> subsystem;    // 1, 2 or none
  std::string source;              // the paper's equation or statement, e.g. "(7)"
  Status status = Status::kInfo;
  std::optional<double> value;     // what was found
  std::optional<double> bound;     // what it is compared with
  std::string relation;            // how value relates to bound when it passes: "<=", ">", ...
  std::string detail;              // one line for a person
};

[[nodiscard]] std::string_view to_string(Kind k);
[[nodiscard]] std::string_view to_string(Status s);

// Pass or fail from a comparison, with the detail chosen by the outcome.
[[nodiscard]] Status pass_if(bool ok);

struct Report {
  std::vector<Check> checks;
  // "fail" when any a priori or a posteriori check fails; evidence and printed-parameter
  // checks are reported but do not decide the verdict.
  [[nodiscard]] bool passed() const;
  [[nodiscard]] std::vector<const Check*> deciding_failures() const;
};

}  // namespace chaintune::verify
