// The tuner on a small, fast problem: the gains it returns meet every constraint they were
// asked to meet (checked again from scratch), it does at least as well as the hand change that
// is known to help, results do not depend on the thread count, a stop returns the best point so
// far, and the adversary finds a scenario at least as bad as the worst of a random sample.

#include "chaintune/sim/lanes.h"
#include "chaintune/tune/tuner.h"

#include <gtest/gtest.h>

#include "support/studies.h"

#include <random>

#include "chaintune/core/error.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/verify/verifier.h"

namespace chaintune::tune {
namespace {

// The paper's gains on a 15 s horizon; the sinusoidal target keeps f1' != 0.
sim::Study small_study() {
  sim::Study s = testing::paper_like(0.05, 0.1, 0.0);
  s.gains.sub2.l = {1.0, 1.0, 1.0};  // the paper's: the tuner starts from them
  s.initial = {1.0, 1.0, 0.5, -0.5, 0.0};
  s.simulation.horizon = 15.0;
  s.simulation.control_period = 2e-3;
  s.tau_max = {6.0, 6.0};
  return s;
}

Options small_options() {
  Options o;
  o.free = {{"sub2.l1", 0.2, 10.0, true}, {"sub2.l2", 0.2, 10.0, true}, {"sub2.l3", 0.2, 10.0, true}};
  o.adversary.bound = {0.05, 0.1};
  o.adversary.rate = {0.1, 0.1};
  o.adversary.initial_half_width = {0.0, 0.0, 0.0, 0.0, 0.0};  // no corners: a quick W
  o.global_evaluations = 24;
  o.local_evaluations = 12;
  o.rounds = 2;
  o.adversary_evaluations = 12;
  return o;
}

TEST(Tuner, ReturnedGainsMeetEveryConstraintCheckedFromScratch) {
  const sim::Study s = small_study();
  const Options o = small_options();
  const TuneResult r = tune(s, o);
  ASSERT_TRUE(r.best_eval.feasible());
  // Peak torque within tau_max on every scenario of W, b_i max|tau_ir| <= a_ib, and settling:
  // re-simulated here without the tuner's objective code.
  for (const Scenario& sc : r.w) {
    sim::Study run = apply(s, sc);
    run.gains = r.best;
    run.tau_max = {INFINITY, INFINITY};
    const sim::RunSummary x = sim::simulate(run);
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(x.sub[i].peak_torque, s.tau_max[i]) << sc.label;
      EXPECT_LE(r.best.subsystem(i + 1).b * x.sub[i].max_abs_tau_r, r.best.subsystem(i + 1).a_b) << sc.label;
    }
  }
  // The a priori conditions of Theorem 5 for the class, by the verifier.
  sim::Study cls = s;
  cls.gains = r.best;
  model::SlopeLimitedDisturbance d1, d2;
  d1.bound = 0.05;
  d1.rate = 0.1;
  d2.bound = 0.1;
  d2.rate = 0.1;
  cls.d1 = model::Disturbance(d1);
  cls.d2 = model::Disturbance(d2);
  for (const verify::Check& c : verify::a_priori_checks(cls))
    EXPECT_NE(c.status, verify::Status::kFail) << c.id << ": " << c.detail;
  // Within the bounds it was given.
  for (std::size_t i = 0; i < o.free.size(); ++i) {
    EXPECT_GE(r.best_values[i], o.free[i].lo);
    EXPECT_LE(r.best_values[i], o.free[i].hi);
  }
}

TEST(Tuner, SaturationAndChatteringCapsHoldOnTheReturnedGains) {
  // effort = saturate: saturation acts in the loop and the saturated fraction is capped; a cap
  // on the torque's total variation per second as well. Both re-measured from scratch.
  sim::Study s = small_study();
  s.tau_max = {3.0, 3.0};
  Options o = small_options();
  o.effort = Effort::kSaturate;
  o.max_saturated_fraction = 0.02;
  o.max_torque_variation_rate = 300.0;
  const TuneResult r = tune(s, o);
  ASSERT_TRUE(r.best_eval.feasible());
  for (const Scenario& sc : r.w) {
    sim::Study run = apply(s, sc);
    run.gains = r.best;  // tau_max stays: saturation in the loop
    const sim::RunSummary x = sim::simulate(run);
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(x.sub[i].saturated_fraction, 0.02) << sc.label;
      EXPECT_LE(x.sub[i].torque_variation / x.t_end, 300.0) << sc.label;
    }
  }
}

TEST(Tuner, DoesAtLeastAsWellAsTheKnownHandChange) {
  // The paper's l = (1, 1, 1) of subsystem 2 are marginal in the linear limit; l = (1, 2, 3)
  // settles. The tuner must end no worse than that hand change on the same W.
  const sim::Study s = small_study();
  const Options o = small_options();
  const TuneResult r = tune(s, o);
  control::Theorem5Gains hand = s.gains;
  hand.sub2.l = {1.0, 2.0, 3.0};
  const Evaluation by_hand = evaluate(s, hand, r.w, o, INFINITY);
  ASSERT_TRUE(by_hand.feasible());
  EXPECT_LE(r.best_eval.worst_cost, by_hand.worst_cost);
  EXPECT_LT(r.best_eval.worst_cost, r.start_eval.worst_cost);
  EXPECT_LT(r.best_eval.worst_cost, s.simulation.horizon);  // settles in every scenario
}

TEST(Tuner, TheSameSeedGivesTheSameResultOnOneAndTwoThreads) {
  const sim::Study s = small_study();
  Options o = small_options();
  o.global = GlobalAlgorithm::kCrs2;  // a random algorithm, so the seed matters
  o.threads = 1;
  const TuneResult a = tune(s, o);
  o.threads = 2;
  const TuneResult b = tune(s, o);
  EXPECT_EQ(a.best_values, b.best_values);
  EXPECT_EQ(a.best_eval.objective, b.best_eval.objective);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
  EXPECT_EQ(a.w.size(), b.w.size());
}

TEST(Tuner, AStopReturnsTheBestPointSoFar) {
  const sim::Study s = small_study();
  const Options o = small_options();
  int asked = 0;
  Callbacks cb;
  cb.stop = [&asked] { return ++asked > 15; };
  const TuneResult r = tune(s, o, cb);
  EXPECT_EQ(r.termination, TuneEnd::kStopped);
  // The best is the best feasible candidate of the history (lowest objective on the first W).
  double best = INFINITY;
  std::vector<double> where;
  for (const HistoryRow& h : r.history)
    if ((h.phase == "search" || h.phase == "start") && h.feasible && h.objective < best) {
      best = h.objective;
      where = h.parameters;
    }
  ASSERT_FALSE(where.empty());
  EXPECT_EQ(r.best_values, where);
  EXPECT_EQ(r.best_eval.objective, best);  // re-evaluated on the same (unchanged) W
}

TEST(Adversary, FindsAScenarioAtLeastAsBadAsTheWorstOfARandomSample) {
  const sim::Study s = small_study();
  Options o = small_options();
  o.adversary_evaluations = 60;
  o.adversary.initial_half_width = {0.3, 0.3, 0.3, 0.3, 0.3};
  control::Theorem5Gains g = s.gains;
  g.sub2.l = {1.0, 2.0, 3.0};
  for (Family family : {Family::kSlopeLimited, Family::kMultisine}) {
    const AdversaryResult a = search_adversary(s, g, o, family, "adversary", SearchOptions{}, {});
    EXPECT_EQ(a.evaluations, 1 + o.adversary_evaluations);
    // 60 scenarios drawn uniformly from the same parameterisation of the class.
    const AdversarySpace space = adversary_space(s, o, family);
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst_random = 0.0;
    for (int k = 0; k < 60; ++k) {
      std::vector<double> theta(space.dimension());
      for (double& x : theta) x = u(rng);
      const sim::Study run = apply(simulated_study(s, g, o), space.scenario(theta, "random"));
      worst_random = std::max(worst_random, scenario_cost(sim::simulate(run), s.simulation.horizon));
    }
    EXPECT_GE(a.cost, worst_random) << to_string(family);
    // And the scenario it returns is inside the class and replays to its cost.
    EXPECT_LE(a.scenario.d1.sup_abs(), o.adversary.bound[0] + 1e-12);
    EXPECT_LE(a.scenario.d2.sup_rate(), o.adversary.rate[1] + 1e-12);
    const sim::Study replay = apply(simulated_study(s, g, o), a.scenario);
    EXPECT_EQ(scenario_cost(sim::simulate_as_in_batch(replay), s.simulation.horizon), a.cost);
  }
}

TEST(Tuner, ProblemsThatCannotBePosedAreRefusedNamingTheKey) {
  sim::Study s = small_study();
  Options o = small_options();
  auto message = [&] {
    try {
      validate_problem(s, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(), "");
  s.tau_max = {INFINITY, 6.0};
  EXPECT_NE(message().find("actuator.tau_max: expected finite torque limits"), std::string::npos);
  s = small_study();
  o.free.clear();
  EXPECT_NE(message().find("tune.free: expected at least one free gain"), std::string::npos);
  o = small_options();
  o.free[0].name = "sub2.l4";
  EXPECT_NE(message().find("tune.free.sub2.l4"), std::string::npos);
  o = small_options();
  o.free[1].lo = 5.0;
  o.free[1].hi = 1.0;
  EXPECT_NE(message().find("tune.free.sub2.l2: expected bounds [lo, hi] with lo < hi"), std::string::npos);
  o = small_options();
  o.adversary.bound = {0.01, 0.1};  // the study's own d1 reaches 0.05
  EXPECT_NE(message().find("tune.adversary.bound"), std::string::npos);
}

}  // namespace
}  // namespace chaintune::tune
