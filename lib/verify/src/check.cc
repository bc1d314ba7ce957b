#include "chaintune/verify/check.h"

namespace chaintune::verify {

std::string_view to_string(Kind k) {
  switch (k) {
    case Kind::kAPriori: return "a priori";
    case Kind::kAPosteriori: return "a posteriori";
    case Kind::kEvidence: return "evidence";
    case Kind::kPrinted: return "printed";
  }
  return "?";
}

std::string_view to_string(Status s) {
  switch (s) {
    case Status::kPass: return "pass";
    case Status::kFail: return "fail";
    case Status::kWarn: return "warn";
    case Status::kInfo: return "info";
  }
  return "?";
}

Status pass_if(bool ok) { return ok ? Status::kPass : Status::kFail; }

std::vector<const Check*> Report::deciding_failures() const {
  std::vector<const Check*> out;
  for (const Check& c : checks)
    if (c.status == Status::kFail && (c.kind == Kind::kAPriori || c.kind == Kind::kAPosteriori))
      out.push_back(&c);
  return out;
}

bool Report::passed() const { return deciding_failures().empty(); }

}  // namespace chaintune::verify
