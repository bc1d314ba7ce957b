// The tuner's sampled objective against hand-computed values: the censored cost of a run, each
// statistic (worst, quantile, CVaR) on a small sample worked out on paper, the combination with
// W's worst case, common random numbers (a candidate scores the same at any thread count), and
// the early abort's costs as lower bounds of the true ones.

#include "chaintune/tune/objective.h"

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/tune/front.h"
#include "chaintune/tune/tuner.h"
#include "support/studies.h"

namespace chaintune::tune {
namespace {

TEST(SampledCost, IsTheSettlingTimeOrTheStatedCensoredValue) {
  sim::RunSummary settled;
  settled.settled = true;
  settled.overall_settling_time = 7.5;
  EXPECT_EQ(sampled_cost(settled, 80.0), 7.5);
  sim::RunSummary outside;  // not settled by the dwell rule
  outside.t_end = 40.0;
  EXPECT_EQ(sampled_cost(outside, 80.0), 80.0);
  sim::RunSummary diverged = outside;
  diverged.diverged = true;
  diverged.diverged_at = 3.0;
  EXPECT_EQ(sampled_cost(diverged, 80.0), 80.0);
  sim::RunSummary given_up = outside;  // given up at the incumbent's 12 s: a lower bound
  given_up.gave_up = true;
  given_up.t_end = 12.0;
  EXPECT_EQ(sampled_cost(given_up, 80.0), 12.0);

  Options o;
  EXPECT_EQ(censored_value(o, 40.0), 80.0);  // twice the horizon by default
  o.censored_value = 55.0;
  EXPECT_EQ(censored_value(o, 40.0), 55.0);
}

TEST(RiskStatistic, MatchesTheValuesWorkedOutByHand) {
  // Five costs, sorted 1 2 3 4 5.
  const std::vector<double> c = {5.0, 1.0, 3.0, 2.0, 4.0};
  EXPECT_EQ(risk_statistic(c, Objective::kWorst, 0.9), 5.0);
  // Quantile: c_(ceil(level N)); c_(1) at level 0.
  EXPECT_EQ(risk_statistic(c, Objective::kQuantile, 0.0), 1.0);
  EXPECT_EQ(risk_statistic(c, Objective::kQuantile, 0.5), 3.0);  // ceil(2.5) = 3
  EXPECT_EQ(risk_statistic(c, Objective::kQuantile, 0.6), 3.0);  // ceil(3.0) = 3
  EXPECT_EQ(risk_statistic(c, Objective::kQuantile, 0.61), 4.0);
  EXPECT_EQ(risk_statistic(c, Objective::kQuantile, 0.9), 5.0);
  // CVaR: the mean of the worst (1 - level) N samples, the boundary one by its fraction.
  EXPECT_DOUBLE_EQ(risk_statistic(c, Objective::kCvar, 0.0), 3.0);                // the mean
  EXPECT_DOUBLE_EQ(risk_statistic(c, Objective::kCvar, 0.5), (5 + 4 + 0.5 * 3) / 2.5);  // 2.5 samples
  EXPECT_DOUBLE_EQ(risk_statistic(c, Objective::kCvar, 0.7), (5 + 0.5 * 4) / 1.5);      // 1.5 samples
  EXPECT_DOUBLE_EQ(risk_statistic(c, Objective::kCvar, 0.8), 5.0);                      // 1 sample
  EXPECT_NEAR(risk_statistic(c, Objective::kCvar, 0.999999), 5.0, 1e-9);               // -> the largest
  // A censored sample enters at its value.
  const std::vector<double> censored = {10.0, 12.0, 80.0, 11.0};
  EXPECT_DOUBLE_EQ(risk_statistic(censored, Objective::kCvar, 0.5), (80.0 + 12.0) / 2.0);
  EXPECT_EQ(risk_statistic(censored, Objective::kQuantile, 0.5), 11.0);
  EXPECT_TRUE(std::isinf(risk_statistic({}, Objective::kCvar, 0.5)));
}

TEST(RiskStatistic, IsMonotoneInEveryCost) {
  // What the early abort relies on: lower bounds of costs give a lower bound of the statistic.
  const std::vector<double> c = {3.0, 9.0, 4.0, 7.0, 1.0, 6.0, 2.0};
  for (Objective ob : {Objective::kWorst, Objective::kQuantile, Objective::kCvar})
    for (double level : {0.0, 0.3, 0.5, 0.9})
      for (std::size_t j = 0; j < c.size(); ++j) {
        std::vector<double> lower = c;
        lower[j] -= 2.5;
        EXPECT_LE(risk_statistic(lower, ob, level), risk_statistic(c, ob, level)) << to_string(ob) << level << j;
      }
}

// A small problem: the paper's gains on a 12 s horizon, W = the nominal scenario, and sampled
// studies that differ in the control period, the jitter, the noise and the torque limit.
struct Small {
  sim::Study study;
  Options options;
  std::vector<Scenario> w;
  std::vector<sim::Study> sampled;
};

Small small_problem() {
  Small p;
  sim::Study& s = p.study;
  s = testing::paper_like(0.05, 0.1, 0.0);
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  s.initial = {1.0, 1.0, 0.5, -0.5, 0.0};
  s.simulation.horizon = 12.0;
  s.simulation.control_period = 2e-3;
  s.tau_max = {6.0, 6.0};
  p.options.free = {{"sub2.l1", 0.2, 10.0, true}};
  p.options.adversary.bound = {0.05, 0.1};
  p.options.adversary.rate = {0.1, 0.1};
  p.options.adversary.initial_half_width = {0.0, 0.0, 0.0, 0.0, 0.0};
  p.options.objective = Objective::kCvar;
  p.options.risk_level = 0.5;
  p.w = {{"nominal", s.initial, s.d1, s.d2}};
  for (int j = 0; j < 6; ++j) {
    sim::Study x = s;
    x.simulation.control_period = j % 2 == 0 ? 1e-3 : 2e-3;
    x.imperfections.jitter = 0.05 * j;
    x.imperfections.noise = {1e-4 * j, 1e-4 * j, 0.0, 0.0, 0.0};
    x.imperfections.seed = 1 + j;
    x.tau_max = {3.0 + j, 3.0 + j};
    x.initial.e1 = 0.5 + 0.3 * j;
    if (j == 5) x.simulation.horizon = 2.0;  // cannot settle: censored
    p.sampled.push_back(x);
  }
  return p;
}

TEST(Evaluate, CombinesWsWorstCaseWithTheCvarOfTheSampledCosts) {
  const Small p = small_problem();
  const Evaluation e = evaluate(p.study, p.study.gains, p.w, p.options, INFINITY, p.sampled);
  ASSERT_TRUE(e.simulated);
  ASSERT_EQ(e.sampled_runs.size(), p.sampled.size());
  // Each sampled study run alone, as a batch would run it (its own tau_max and imperfections).
  const double censored = censored_value(p.options, p.study.simulation.horizon);
  std::vector<double> costs;
  long unsettled = 0;
  for (const sim::Study& x : p.sampled) {
    const sim::RunSummary r = sim::simulate_as_in_batch(x);
    if (r.settled) {
      costs.push_back(*r.overall_settling_time);
    } else {
      costs.push_back(censored);
      ++unsettled;
    }
  }
  EXPECT_EQ(e.sampled_not_settled, unsettled);
  EXPECT_GE(unsettled, 1);  // the 2 s horizon
  // CVaR at 0.5 of six costs: the mean of the worst three.
  std::sort(costs.begin(), costs.end());
  const double cvar = (costs[3] + costs[4] + costs[5]) / 3.0;
  EXPECT_NEAR(e.sampled_value, cvar, 1e-12);
  EXPECT_EQ(e.value, std::max(e.worst_cost, e.sampled_value));
  EXPECT_NEAR(e.objective, e.value + e.tie + 10.0 * p.study.simulation.horizon * e.violation(), 1e-9);
  // Without sampled studies the value is W's worst alone.
  const Evaluation w_only = evaluate(p.study, p.study.gains, p.w, p.options, INFINITY);
  EXPECT_EQ(w_only.worst_cost, e.worst_cost);
  EXPECT_EQ(w_only.value, w_only.worst_cost);
  EXPECT_TRUE(std::isinf(w_only.sampled_value));
}

TEST(Evaluate, TheSameCandidateScoresTheSameAtAnyThreadCount) {
  Small p = small_problem();
  p.options.threads = 1;
  const Evaluation one = evaluate(p.study, p.study.gains, p.w, p.options, INFINITY, p.sampled);
  p.options.threads = 2;
  const Evaluation two = evaluate(p.study, p.study.gains, p.w, p.options, INFINITY, p.sampled);
  EXPECT_EQ(one.objective, two.objective);
  EXPECT_EQ(one.sampled_value, two.sampled_value);
  for (std::size_t j = 0; j < one.sampled_runs.size(); ++j)
    EXPECT_EQ(one.sampled_runs[j].overall_settling_time, two.sampled_runs[j].overall_settling_time) << j;
}

TEST(Evaluate, RunsGivenUpEarlyGiveALowerBoundOfTheValue) {
  const Small p = small_problem();
  const Evaluation full = evaluate(p.study, p.study.gains, p.w, p.options, INFINITY, p.sampled);
  for (Objective ob : {Objective::kWorst, Objective::kQuantile, Objective::kCvar}) {
    Options o = p.options;
    o.objective = ob;
    const Evaluation exact = evaluate(p.study, p.study.gains, p.w, o, INFINITY, p.sampled);
    const Evaluation early = evaluate(p.study, p.study.gains, p.w, o, 1.0, p.sampled);
    EXPECT_FALSE(early.complete);
    EXPECT_LE(early.sampled_value, exact.sampled_value) << to_string(ob);
    EXPECT_LE(early.value, exact.value) << to_string(ob);
  }
  EXPECT_TRUE(full.complete);
}

TEST(Tuner, WithSampledScenariosTheResultIsTheSameOnOneAndTwoThreads) {
  Small p = small_problem();
  p.options.global = GlobalAlgorithm::kCrs2;
  p.options.global_evaluations = 10;
  p.options.local_evaluations = 4;
  p.options.local_starts = 1;
  p.options.rounds = 1;
  p.options.adversary_evaluations = 4;
  p.options.objective = Objective::kQuantile;
  p.options.threads = 1;
  const TuneResult a = tune(p.study, p.options, {}, p.sampled);
  p.options.threads = 2;
  const TuneResult b = tune(p.study, p.options, {}, p.sampled);
  EXPECT_EQ(a.best_values, b.best_values);
  EXPECT_EQ(a.best_eval.objective, b.best_eval.objective);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
  EXPECT_EQ(a.sampled, p.sampled.size());
  // The returned value is the complete evaluation's (no given-up run behind it).
  EXPECT_TRUE(a.best_eval.complete);
}

// Racing against full evaluation: every candidate of the last race is judged on every sampled
// scenario, and its evaluation is evaluate()'s to the bit (the claimed value is never a raced
// estimate); the others were raced out after fewer, the better half going on each time.
TEST(EvaluateGeneration, TheLastRaceIsTheFullEvaluationAndTheOthersAreRacedOut) {
  Small p = small_problem();
  for (int j = 0; j < 2; ++j) p.sampled.push_back(p.sampled[static_cast<std::size_t>(j)]);  // 8 scenarios
  p.sampled[6].initial.e1 = 2.0;
  p.sampled[7].imperfections.seed = 99;
  std::vector<control::Theorem5Gains> gains;
  for (double l1 : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    control::Theorem5Gains g = p.study.gains;
    g.sub2.l[0] = l1;
    gains.push_back(g);
  }
  p.options.racing = true;
  p.options.racing_samples = 2;  // races on 2, 4, then all 8 scenarios: 5, 3, then 2 candidates
  const std::vector<Evaluation> raced = evaluate_generation(p.study, gains, p.w, p.options, INFINITY, p.sampled);
  ASSERT_EQ(raced.size(), gains.size());
  int last = 0, out = 0;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const Evaluation full = evaluate(p.study, gains[i], p.w, p.options, INFINITY, p.sampled);
    const Evaluation& e = raced[i];
    if (e.raced_out) {
      ++out;
      EXPECT_LT(e.sampled_judged, p.sampled.size()) << i;
      EXPECT_TRUE(e.sampled_judged == 2 || e.sampled_judged == 4) << e.sampled_judged;
    } else {
      ++last;
      EXPECT_EQ(e.race, 2) << i;
      EXPECT_EQ(e.sampled_judged, p.sampled.size()) << i;
      EXPECT_EQ(e.objective, full.objective) << i;
      EXPECT_EQ(e.sampled_value, full.sampled_value) << i;
      EXPECT_EQ(e.worst_cost, full.worst_cost) << i;
    }
    // W is always judged whole, so W's worst case is each candidate's own.
    EXPECT_EQ(e.worst_cost, full.worst_cost) << i;
  }
  EXPECT_EQ(last, 2);
  EXPECT_EQ(out, 3);
  // The best full evaluation is among the last race's: racing never drops the winner here, and
  // a raced-out candidate is one the better half beat at its race.
  double best_full = INFINITY, best_last = INFINITY;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    best_full = std::min(best_full, evaluate(p.study, gains[i], p.w, p.options, INFINITY, p.sampled).objective);
    if (!raced[i].raced_out) best_last = std::min(best_last, raced[i].objective);
  }
  EXPECT_EQ(best_last, best_full);
  // Without racing every candidate is evaluate()'s.
  p.options.racing = false;
  const std::vector<Evaluation> all = evaluate_generation(p.study, gains, p.w, p.options, INFINITY, p.sampled);
  for (std::size_t i = 0; i < gains.size(); ++i) {
    EXPECT_FALSE(all[i].raced_out);
    EXPECT_EQ(all[i].objective, evaluate(p.study, gains[i], p.w, p.options, INFINITY, p.sampled).objective) << i;
  }
}

// The population search on the tuner: the same tune on one and two threads, and the start
// judged as a member of the first generation.
TEST(Tuner, ThePopulationSearchIsTheSameOnOneAndTwoThreads) {
  Small p = small_problem();
  p.options.free = {{"sub2.l1", 0.2, 10.0, true}, {"sub2.l2", 0.2, 10.0, true}};
  p.options.global = GlobalAlgorithm::kCmaes;
  p.options.global_evaluations = 24;
  p.options.local = LocalAlgorithm::kNone;
  p.options.rounds = 1;
  p.options.adversary_evaluations = 4;
  p.options.racing_samples = 2;
  p.options.threads = 1;
  const TuneResult a = tune(p.study, p.options, {}, p.sampled);
  p.options.threads = 2;
  const TuneResult b = tune(p.study, p.options, {}, p.sampled);
  EXPECT_EQ(a.best_values, b.best_values);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
  // history: the start, then the first generation, whose first member is the start again.
  ASSERT_GT(a.history.size(), 2u);
  EXPECT_EQ(a.history[1].parameters, a.history[0].parameters);
  EXPECT_TRUE(a.best_eval.complete);
  EXPECT_LE(a.best_eval.objective, a.start_eval.objective);
}

// The front on the tuner: every entry is feasible, none dominates another, they are sorted by
// the first axis, and each entry's axes are its evaluation on the final W, exact (every run to
// the horizon); an included design is on the front or dominated by a point of it.
TEST(Tuner, TheFrontIsNonDominatedExactAndHoldsTheIncludedDesigns) {
  Small p = small_problem();
  p.options.free = {{"sub2.l1", 0.2, 10.0, true}, {"sub2.l2", 0.2, 10.0, true}};
  p.options.objective = Objective::kFront;
  p.options.front_axes = {FrontAxis::kWorstW, FrontAxis::kSampled};
  p.options.global_evaluations = 48;
  p.options.population = 8;
  p.options.local = LocalAlgorithm::kNone;
  p.options.rounds = 1;
  p.options.adversary_evaluations = 4;
  p.options.front_include_values = {{0.7, 2.5}};
  p.options.sampled_samples = static_cast<long>(p.sampled.size());
  const TuneResult r = tune(p.study, p.options, {}, p.sampled);
  ASSERT_FALSE(r.front.empty());
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    const FrontEntry& e = r.front[i];
    EXPECT_TRUE(e.eval.feasible()) << i;
    if (i > 0) {
      EXPECT_LE(r.front[i - 1].axes[0], e.axes[0]);
    }
    for (std::size_t j = 0; j < r.front.size(); ++j) {
      if (j != i) {
        EXPECT_FALSE(dominates({{}, r.front[j].axes, 0.0}, {{}, e.axes, 0.0})) << j << " over " << i;
      }
    }
    const Evaluation exact = evaluate(p.study, e.gains, r.w, p.options, INFINITY, p.sampled);
    EXPECT_EQ(e.axes, front_axes(exact, p.options)) << i;
    EXPECT_TRUE(exact.complete);
  }
  control::Theorem5Gains g = p.study.gains;
  g.sub2.l[0] = 0.7;
  g.sub2.l[1] = 2.5;
  const std::vector<double> included = front_axes(evaluate(p.study, g, r.w, p.options, INFINITY, p.sampled), p.options);
  bool covered = false;
  for (const FrontEntry& e : r.front)
    covered = covered || e.axes == included || dominates({{}, e.axes, 0.0}, {{}, included, 0.0});
  EXPECT_TRUE(covered);
}

}  // namespace
}  // namespace chaintune::tune
