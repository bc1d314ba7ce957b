// The rows of a sweep and where settling is lost along an axis; the chains-alone model against
// the closed loop where the two must agree.

#include "chaintune/workflow/sweep_rows.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace chaintune::workflow {
namespace {

io::SweepResult result(const std::string& status, double residual, double settling = 10.0) {
  io::SweepResult r;
  r.status = status == "settled" ? sim::RunStatus::kSettled : sim::RunStatus::kNotSettled;
  r.residual_band = {0.0, residual};
  r.tolerance = 0.01;
  if (status == "settled") r.settling = {1.0, settling}, r.overall = settling;
  // A band entered only by a dip: not settled by the dwell rule, entered too late to confirm.
  if (status == "late") r.entered_too_late = {std::nullopt, 38.0};
  return r;
}

TEST(SweepRows, AClaimIsMetOnlyByARunThatSettledByIt) {
  // Subsystem 2 (settling 10 s) against a claim of 10 s (met: settled by it, boundary included)
  // and of 9.99 s (missed); a run that did not settle never meets a claim; subsystem 1 has none.
  io::SweepFile s;
  s.claim = {std::nullopt, 10.0};
  std::vector<io::SweepResult> rows = {result("settled", 0.001), result("not_settled", 0.02), result("late", 0.03)};
  judge_claims(s, rows);
  EXPECT_EQ(rows[0].meets_claim[1], true);
  EXPECT_EQ(rows[1].meets_claim[1], false);
  EXPECT_EQ(rows[2].meets_claim[1], false);
  for (const io::SweepResult& r : rows) EXPECT_FALSE(r.meets_claim[0].has_value());
  s.claim[1] = 9.99;
  judge_claims(s, rows);
  EXPECT_EQ(rows[0].meets_claim[1], false);
}

TEST(SweepRows, SettlingIsLostAtTheFirstRunOutsideTheBand) {
  io::SweepFile s;
  s.variants = {{"a", "", {}, io::SweepModel::kClosedLoop}, {"b", "", {}, io::SweepModel::kClosedLoop}};
  s.axis = io::SweepAxis{"simulation.control_period", {{"1", 1.0}, {"2", 2.0}, {"3", 3.0}, {"4", 4.0}}, {1, 2, 3, 4}, false, ""};
  std::vector<io::SweepRun> runs(8);
  for (std::size_t j = 0; j < 8; ++j) {
    runs[j].variant = j / 4;
    runs[j].point = j % 4;
  }
  // a: settles at 1 and 2, not at 3, settles again at 4. b: enters the band at 2 only by a dip
  // (entered too late to confirm).
  const std::vector<io::SweepResult> results = {result("settled", 0.001), result("settled", 0.005),
                                            result("not_settled", 0.02), result("settled", 0.001),
                                            result("settled", 0.001), result("late", 0.03),
                                            result("settled", 0.001), result("settled", 0.001)};
  const auto r = settling_ranges(s, runs, results);
  EXPECT_EQ(r[0].settles_up_to, 1u);
  EXPECT_EQ(r[0].lost_from, 2u);
  EXPECT_EQ(r[1].settles_up_to, 0u);
  EXPECT_EQ(r[1].lost_from, 1u);
  // Settling within 10% of the first value's: a up to 1 (lost at 2), b only at 0 (a dip at 1).
  EXPECT_EQ(r[0].unchanged_up_to, 1u);
  EXPECT_EQ(r[1].unchanged_up_to, 0u);
  // A run that settles, inside the band, but three times slower ends the unchanged range.
  std::vector<io::SweepResult> slower = results;
  slower[1] = result("settled", 0.001, 30.0);
  const auto q = settling_ranges(s, runs, slower);
  EXPECT_EQ(q[0].unchanged_up_to, 0u);
  EXPECT_EQ(q[0].settles_up_to, 1u);
  // The CSV has a row per run, the axis value in its own column.
  const std::string csv = io::sweep_csv(s, runs, results);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_NE(csv.find("index,variant,simulation.control_period,status"), std::string::npos);
  EXPECT_NE(csv.find("\n6,\"b\",3,settled"), std::string::npos) << csv;
}

TEST(SweepRows, ChainsAloneAgreeWithTheClosedLoopWhereTheyMust) {
  // Without disturbances and on a straight target at constant speed (f1' = 0), subsystem 1 of
  // the closed loop is exactly the Lemma 4 chain on (e1, ut1): eps1 = 0, so the filter stays
  // at 0 and tau1 = v_2. The closed loop holds tau1 over each period, the chain is RK4 of the
  // continuous law: their settling times agree to about a period. Subsystem 2 differs by the
  // coupling x3 ut1, which the chains drop.
  sim::Study s;
  model::ConstantVelocityTarget t;
  t.velocity = {1.0, 0.0};
  s.target = model::Target(t);
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  const auto chains = sim::simulate_nominal_chains(s);
  const sim::RunSummary loop = sim::simulate(s);
  ASSERT_TRUE(chains[0].settling_time && loop.sub[0].settling_time);
  EXPECT_NEAR(*chains[0].settling_time, *loop.sub[0].settling_time, 2.0 * s.simulation.control_period);
  const io::SweepResult r = sweep_result(s, chains);
  EXPECT_TRUE(std::isnan(r.torque_variation_rate[0]));  // not measured for chains
  EXPECT_EQ(r.settling[0], chains[0].settling_time);
}

}  // namespace
}  // namespace chaintune::workflow

namespace chaintune::workflow {
namespace {

TEST(SweepRows, TheReportQuotesTheStudysResidualWindowAndDwell) {
  // A study with its own residual window and dwell: the rows carry them, and the report's
  // captions quote them (not the defaults' "last 10%").
  sim::Study s;
  s.simulation.horizon = 4.0;
  s.metrics.residual_window = 0.25;
  s.metrics.dwell_seconds = 0.5;
  const io::SweepResult r = sweep_result(s, sim::simulate(s));
  EXPECT_EQ(r.residual_window, 0.25);
  EXPECT_EQ(r.dwell, 0.5);
  io::SweepFile f;
  f.variants = {{"a", "", {}, io::SweepModel::kClosedLoop}};
  std::vector<io::SweepRun> runs(1);
  const auto tables = io::sweep_tables(f, runs, {r}, {});
  ASSERT_FALSE(tables.empty());
  EXPECT_NE(tables.front().caption.find("over the last 25% of the horizon"), std::string::npos) << tables.front().caption;
  EXPECT_NE(tables.front().caption.find("within the last 0.5 s"), std::string::npos) << tables.front().caption;
  EXPECT_EQ(tables.front().caption.find("10%"), std::string::npos);
  // The defaults read as before.
  EXPECT_EQ(io::residual_window_words({io::SweepResult{}}), "the last 10% of the horizon");
}

}  // namespace
}  // namespace chaintune::workflow
