// The closed loop against independent truth: (22) on the trajectory, convergence to the
// continuous-time solution at order one as the period halves, integrators that must agree,
// the divergence guard, censoring and saturation.

#include "chaintune/sim/simulator.h"

#include <gtest/gtest.h>

#include "support/studies.h"

#include <cmath>

#include "chaintune/core/error.h"
#include "chaintune/sim/batch.h"

namespace chaintune::sim {
namespace {

using testing::paper_like;

TEST(Study, DefaultsAreValidAndABadFieldIsNamed) {
  EXPECT_NO_THROW(validate(Study{}));
  EXPECT_NO_THROW(validate(paper_like()));
  Study s;
  s.simulation.substeps = 0;
  try {
    validate(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "<study>: simulation.substeps: expected an integer in [1, 10000], got 0");
  }
  s = Study{};
  s.gains.sub2.l = {1.0, 1.0};
  EXPECT_THROW((void)simulate(s), InputError);
}

TEST(Simulator, OracleEpsSatisfies22OnTheTrajectory) {
  Study s = paper_like();
  s.simulation.horizon = 10.0;
  s.simulation.log_decimation = 1;
  s.simulation.substeps = 4;
  TrajectoryLog log;
  (void)simulate(s, &log);
  const double theta = s.simulation.control_period;
  // ut1' = v2_k + tau1r_k + f1'(t_k) - f1'(t) + d1(t) on [t_k, t_k + theta), so the mean slope
  // of ut1 over a period minus v2_k differs from eps1_k = tau1r_k + d1(t_k) by at most
  // theta/2 (sup|d1'| + sup|f1''|); sup|d1'| = 0.2, sup|f1''| = 0.2 * 0.5^2 = 0.05.
  const double bound = theta / 2 * (0.2 + 0.05) + 1e-9;
  ASSERT_GT(log.rows.size(), 1000u);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < log.rows.size(); ++k) {
    const auto& a = log.rows[k];
    const auto& b = log.rows[k + 1];
    const double eps_fd = (b.z.ut1 - a.z.ut1) / theta - a.u.tau1h;
    worst = std::max(worst, std::fabs(eps_fd - a.eps1));
  }
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);
}

TEST(Simulator, Remark7EstimateLagsTheExactEpsByOnePeriod) {
  Study s = paper_like();
  s.simulation.horizon = 20.0;
  s.simulation.log_decimation = 1;
  s.simulation.sign_estimate = control::SignEstimate::kRemark7;
  TrajectoryLog log;
  const RunSummary run = simulate(s, &log);
  EXPECT_TRUE(run.sub[0].settling_time.has_value());
  // (h(t_k) - h(t_{k-1})) / theta is the mean of eps1 over the last period: same bound as (22).
  const double bound = s.simulation.control_period / 2 * (0.2 + 0.05) + 1e-9;
  // (The last row is the state at T_end with the output of the last sample, so it is skipped.)
  for (std::size_t k = 1; k + 1 < log.rows.size(); ++k)
    ASSERT_LE(std::fabs(log.rows[k].u.eps1 - log.rows[k - 1].eps1), bound) << "k = " << k;
}

// Subsystem-1 and -2 state at time t from a logged run.
std::array<double, 5> state_at(const TrajectoryLog& log, double t) {
  for (const auto& r : log.rows)
    if (std::fabs(r.t - t) < 1e-9) return {r.z.e1, r.z.ut1, r.z.e2, r.z.xt3, r.z.ut2};
  ADD_FAILURE() << "no row at t = " << t;
  return {};
}

TEST(Simulator, SampledLoopConvergesToContinuousAtOrderOne) {
  // d = 0: eps = tau_r = 0 stays 0, so the sampled loop differs from the continuous one only by
  // the zero-order hold: a first-order method in the period.
  Study s = paper_like();
  s.d1 = s.d2 = model::Disturbance();
  s.simulation.horizon = 2.0;
  s.simulation.log_decimation = 1;
  Study c = s;
  c.simulation.mode = Mode::kContinuous;
  c.simulation.control_period = 1e-4;
  TrajectoryLog ref;
  (void)simulate(c, &ref);
  const double t_check = 2.0;
  const auto exact = state_at(ref, t_check);
  std::vector<double> errors;
  for (double theta : {8e-3, 4e-3, 2e-3, 1e-3}) {
    s.simulation.control_period = theta;
    TrajectoryLog log;
    (void)simulate(s, &log);
    const auto x = state_at(log, t_check);
    double e = 0.0;
    for (int i = 0; i < 5; ++i) e = std::max(e, std::fabs(x[i] - exact[i]));
    errors.push_back(e);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i - 1] / errors[i];
    EXPECT_GT(ratio, 1.7) << "period halving " << i;
    EXPECT_LT(ratio, 2.3) << "period halving " << i;
  }
}

// Subsystem 2 chatters at the edge of its band as it enters it, so its settling time moves by
// milliseconds when the initial state moves by 1e-13 (on either engine): the tests that compare
// such times use the mean over an ensemble of 16 such starts.
std::vector<Study> ensemble(const Study& s) {
  std::vector<Study> out(16, s);
  for (std::size_t k = 0; k < out.size(); ++k) out[k].initial.e2 += static_cast<double>(k) * 1e-13;
  return out;
}

double mean_of(const std::vector<RunSummary>& runs, double (*f)(const RunSummary&)) {
  double m = 0.0;
  for (const RunSummary& r : runs) m += f(r) / static_cast<double>(runs.size());
  return m;
}

TEST(Simulator, SettlingTimesConvergeAsThePeriodHalves) {
  Study s = paper_like();
  s.d1 = s.d2 = model::Disturbance();
  s.simulation.horizon = 30.0;
  std::vector<double> t1, t2;
  for (double theta : {4e-3, 2e-3, 1e-3, 5e-4}) {
    s.simulation.control_period = theta;
    const std::vector<RunSummary> runs = simulate_batch(ensemble(s));
    for (const RunSummary& r : runs) ASSERT_TRUE(r.settled) << theta;
    t1.push_back(mean_of(runs, [](const RunSummary& r) { return *r.sub[0].settling_time; }));
    t2.push_back(mean_of(runs, [](const RunSummary& r) { return *r.sub[1].settling_time; }));
  }
  for (std::size_t i = 2; i < t1.size(); ++i) {
    EXPECT_LT(std::fabs(t1[i] - t1[i - 1]), 0.75 * std::fabs(t1[i - 1] - t1[i - 2]) + 1e-6);
    EXPECT_LT(std::fabs(t2[i] - t2[i - 1]), 0.75 * std::fabs(t2[i - 1] - t2[i - 2]) + 1e-6);
  }
}

TEST(Simulator, IntegratorsAgree) {
  Study s = paper_like();
  s.simulation.horizon = 15.0;
  std::vector<RunSummary> runs;
  for (Integrator i : {Integrator::kRk4, Integrator::kDopri5, Integrator::kRk78}) {
    s.simulation.integrator = i;
    s.simulation.substeps = 2;
    runs.push_back(simulate(s));
  }
  // RK4 at h = 0.5 ms on a plant with smooth disturbances: local error ~ h^5 |x^(5)|, far
  // below 1e-6 over the horizon; the adaptive ones run at 1e-9 tolerances.
  ASSERT_TRUE(runs[0].sub[0].settling_time.has_value());
  for (std::size_t i = 1; i < runs.size(); ++i) {
    ASSERT_TRUE(runs[i].sub[0].settling_time.has_value());
    EXPECT_NEAR(*runs[i].sub[0].settling_time, *runs[0].sub[0].settling_time, 1e-6);
    EXPECT_NEAR(runs[i].sub[1].itae, runs[0].sub[1].itae, 1e-6 * runs[0].sub[1].itae);
  }
}

TEST(Simulator, DivergedRunIsReportedNotThrown) {
  Study s = paper_like();
  s.gains.sub1.l = {-1.0, 1.0};  // destabilising: Lemma 4 needs l_i > 0
  const RunSummary r = simulate(s);
  EXPECT_TRUE(r.diverged);
  ASSERT_TRUE(r.diverged_at.has_value());
  EXPECT_LT(*r.diverged_at, s.simulation.horizon);
  EXPECT_FALSE(r.settled);
  EXPECT_FALSE(r.sub[0].settling_time.has_value());
  EXPECT_FALSE(diagnose(s, r).empty());
}

TEST(Simulator, ShortHorizonIsCensoredNotTheHorizon) {
  Study s = paper_like();
  s.simulation.horizon = 2.0;
  const RunSummary r = simulate(s);
  EXPECT_FALSE(r.diverged);
  EXPECT_FALSE(r.sub[0].settling_time.has_value());
  EXPECT_FALSE(r.overall_settling_time.has_value());
  EXPECT_FALSE(r.settled);
}

TEST(Diagnose, ATolerancejustBelowTheResidualBandIsExplained) {
  // Under a constant disturbance the explicit sign leaves a stationary chatter band; it does
  // not depend on the tolerance, so with the tolerance at a third of it the subsystem cannot
  // settle, and the warning must say why.
  Study s = paper_like();
  s.d1 = model::Disturbance(model::ConstantDisturbance{0.1});
  const double band = simulate(s).sub[0].residual_band;
  ASSERT_GT(band, 0.0);
  s.metrics.tolerance = band / 3;
  const RunSummary r = simulate(s);
  EXPECT_FALSE(r.sub[0].settling_time.has_value());
  const auto w = diagnose(s, r);
  ASSERT_FALSE(w.empty());
  EXPECT_NE(w[0].find("subsystem 1 did not settle, but its residual band"), std::string::npos) << w[0];
}

TEST(Diagnose, SaturationIsReportedWithItsShare) {
  Study s = paper_like();
  s.tau_max = {0.5, 1e9};
  const RunSummary r = simulate(s);
  const auto w = diagnose(s, r);
  ASSERT_GE(w.size(), 1u);
  EXPECT_NE(w[0].find("tau1 was at its limit 0.5 on"), std::string::npos) << w[0];
}

TEST(Diagnose, AnAdaptiveIntegratorOutOfItsStepBudgetEndsTheRunAsFailed) {
  // max_step = period / 200000 needs 2e5 steps per period, beyond the budget of 1e5: the run
  // ends in its first period, reported, not hung (10 periods x 2e5 is within the total bound).
  Study s = paper_like();
  s.simulation.integrator = Integrator::kDopri5;
  s.simulation.horizon = 0.01;
  s.simulation.max_step = s.simulation.control_period / 200000;
  const RunSummary r = simulate(s);
  EXPECT_TRUE(r.integration_failed);
  EXPECT_FALSE(r.diverged);
  EXPECT_FALSE(r.sub[0].settling_time.has_value());
  EXPECT_EQ(r.t_end, 0.0);
  const auto w = diagnose(s, r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("adaptive integrator needed more than 100000 steps"), std::string::npos);
}

TEST(Diagnose, ARunStoppedByItsProgressCallbackSaysSo) {
  Study s = paper_like();
  int calls = 0;
  const RunSummary r = simulate(s, nullptr, [&calls](double) { return ++calls < 2; });
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(calls, 2);
  EXPECT_DOUBLE_EQ(r.t_end, 2 * kProgressStride * s.simulation.control_period);
  EXPECT_FALSE(r.settled);
  EXPECT_NE(diagnose(s, r).at(0).find("stopped at t ="), std::string::npos);
}

TEST(Study, CountsThatWouldOverflowAreRefusedBeforeTheyAreMade) {
  Study s;
  s.simulation.horizon = 1e19 * s.simulation.control_period;  // > 9.2e18 periods
  EXPECT_THROW(validate(s), InputError);
  s = Study{};
  s.simulation.substeps = 100000;  // 4e4 periods x 1e5 = 4e9 steps > 1e9
  EXPECT_THROW(validate(s), InputError);
  s = Study{};
  s.simulation.integrator = Integrator::kRk78;
  s.simulation.max_step = 1e-300;
  EXPECT_THROW(validate(s), InputError);
  s = Study{};
  s.simulation.abs_tol = 1e-300;
  EXPECT_THROW(validate(s), InputError);
}

TEST(Simulator, SummaryOnlyAndLoggedRunsGiveIdenticalMetrics) {
  const Study s = paper_like();
  TrajectoryLog log;
  const RunSummary a = simulate(s), b = simulate(s, &log);
  EXPECT_EQ(a.sub[1].settling_time, b.sub[1].settling_time);
  EXPECT_EQ(a.sub[0].itae, b.sub[0].itae);
  EXPECT_EQ(a.sub[1].torque_variation, b.sub[1].torque_variation);
  EXPECT_EQ(log.rows.size(), 4001u);  // every 10th of 40000 samples, plus T_end
}

TEST(Simulator, ImplicitFilterSignReducesChattering) {
  Study s = paper_like();
  const std::vector<RunSummary> ex = simulate_batch(ensemble(s));
  s.simulation.filter_sign = control::FilterSign::kImplicit;
  const std::vector<RunSummary> im = simulate_batch(ensemble(s));
  for (const RunSummary& r : im) ASSERT_TRUE(r.settled);
  // Why these thresholds. Subsystem 1: the implicit sign removes the filter's switching on the
  // sliding surface, which is nearly all of tau1's variation; measured 1.91 against 0.24 per
  // second on the paper study (7.9x, results/baselines), so 7x keeps a 12% margin and still
  // fails if the implicit sign only halves it. Subsystem 2: its variation comes mostly from the
  // nominal part, which the sign does not touch; measured 446 against 409 (8% less) on the
  // paper study and about 6% on this ensemble's mean, while single runs 1e-13 apart spread by
  // 10%. So the mean of the 16 runs, not each run, must drop, by at least 3% (0.97): half the
  // measured drop, and several times the mean's own spread (a 10% range between runs moves a
  // mean of 16 by about 1%).
  for (std::size_t k = 0; k < im.size(); ++k)
    EXPECT_LT(7.0 * im[k].sub[0].torque_variation, ex[k].sub[0].torque_variation) << k;
  const auto tv2 = [](const RunSummary& r) { return r.sub[1].torque_variation; };
  EXPECT_LT(mean_of(im, tv2), 0.97 * mean_of(ex, tv2));
}

}  // namespace
}  // namespace chaintune::sim
