// The words every report shares: a settling time or "not settled", and the verdict line.
#include <gtest/gtest.h>

#include "chaintune/io/verify_report.h"
#include "chaintune/io/words.h"

namespace chaintune::io {
namespace {

TEST(Words, ARunThatDidNotSettleIsNeverGivenANumber) {
  EXPECT_EQ(settling_words(std::nullopt), "not settled");
  EXPECT_EQ(settling_words(std::nullopt, 2, ""), "not settled");
  EXPECT_EQ(settling_words(12.3456), "12.346 s");
  EXPECT_EQ(settling_words(12.3456, 2), "12.35 s");
  EXPECT_EQ(settling_words(0.0, 3, ""), "0.000");
}

verify::Check check(const char* id, verify::Kind kind, std::optional<int> sub, verify::Status status) {
  verify::Check c(id, kind, sub, "(7)");
  c.status = status;
  return c;
}

TEST(Words, TheVerdictLineNamesOnlyTheChecksThatDecideIt) {
  // Failing a priori and a posteriori checks decide the verdict; a warning, an evidence check
  // and a failing printed parameter (the paper's own, reported beside) do not.
  verify::Report r;
  r.checks = {check("lemma4.k_range", verify::Kind::kAPriori, std::nullopt, verify::Status::kPass),
              check("printed.beta", verify::Kind::kPrinted, 1, verify::Status::kFail),
              check("lemma4.beta_relation", verify::Kind::kAPriori, 2, verify::Status::kFail),
              check("evidence.band", verify::Kind::kEvidence, 1, verify::Status::kFail),
              check("theorem5.finite_time_settling", verify::Kind::kAPosteriori, std::nullopt, verify::Status::kFail),
              check("actuator.peak", verify::Kind::kAPosteriori, 1, verify::Status::kWarn)};
  EXPECT_EQ(verdict_line(r), "fail (failing: lemma4.beta_relation [sub 2], theorem5.finite_time_settling)");
  EXPECT_EQ(check_name(r.checks[1]), "printed.beta [sub 1]");
  for (std::size_t i : {2, 4}) r.checks[i].status = verify::Status::kPass;
  EXPECT_EQ(verdict_line(r), "pass");
}

}  // namespace
}  // namespace chaintune::io
