// Every check, on a study that passes it and one that fails it, with its numbers.

#include "chaintune/sim/lanes.h"
#include "chaintune/verify/verifier.h"

#include <gtest/gtest.h>

#include "support/studies.h"

#include <sys/resource.h>

#include <atomic>
#include <cmath>
#include <cstdio>

#include "chaintune/core/error.h"

namespace chaintune::verify {
namespace {

// sup|f1| = 1.2, inf|f1| = 0.8, sup|f1'| = 0.1 (testing::paper_target).
sim::Study base_study() { return testing::paper_like(0.1, 0.3, 0.0); }

Options fast_options() {
  Options o;
  o.initial_half_width = {0, 0, 0, 0, 0};
  o.sphere_points = 6;
  o.probe_horizon = 40.0;
  o.probe_step = 2e-3;
  o.dilations = {0.5, 1.0, 2.0};
  return o;
}

const Check& find(const std::vector<Check>& checks, const std::string& id, std::optional<int> sub = {}) {
  for (const Check& c : checks)
    if (c.id == id && c.subsystem == sub) return c;
  ADD_FAILURE() << "no check " << id;
  static const Check none;
  return none;
}

TEST(APriori, KRangeAndWeights) {
  sim::Study s = base_study();
  auto c = a_priori_checks(s);
  EXPECT_EQ(find(c, "lemma4.k_range").status, Status::kPass);
  EXPECT_DOUBLE_EQ(*find(c, "lemma4.k_range").value, -2.0 / 7.0);
  EXPECT_EQ(find(c, "lemma4.r_positive", 2).status, Status::kPass);
  EXPECT_NEAR(*find(c, "lemma4.r_positive", 2).value, 3.0 / 7.0, 1e-15);
  EXPECT_NEAR(*find(c, "lemma4.r_positive", 2).bound, 2.0 / 7.0, 1e-15);

  s.gains.set_k(-0.4);  // r_3 = 0.2 < -k = 0.4 (loads, since every r_i > 0)
  c = a_priori_checks(s);
  EXPECT_EQ(find(c, "lemma4.r_positive", 2).status, Status::kFail);
  EXPECT_NEAR(*find(c, "lemma4.r_positive", 2).value, 0.2, 1e-15);
  EXPECT_EQ(find(c, "lemma4.r_positive", 1).status, Status::kPass);  // r_2 = 0.6 > 0.4

  s.gains.set_k(0.0);
  EXPECT_EQ(find(a_priori_checks(s), "lemma4.k_range").status, Status::kFail);
}

TEST(APriori, OddPQ) {
  sim::Study s = base_study();  // the paper's gains: p = 5, q = 7
  EXPECT_EQ(find(a_priori_checks(s), "lemma4.pq_odd").status, Status::kPass);
  EXPECT_NEAR(*find(a_priori_checks(s), "lemma4.pq_odd").value, 5.0 / 7.0, 1e-15);
  s.gains.set_pq(4, 7);  // only reachable from code: the loader refuses even p
  EXPECT_EQ(find(a_priori_checks(s), "lemma4.pq_odd").status, Status::kFail);
  s.gains.set_k(s.gains.k());  // k given directly
  EXPECT_EQ(find(a_priori_checks(s), "lemma4.pq_odd").status, Status::kInfo);
}

TEST(APriori, BetaRelationWhenGivenExplicitly) {
  sim::Study s = base_study();
  s.gains.sub2.beta = {5.0 / 7.0, 7.0 / 5.0, 3.0};
  EXPECT_EQ(find(a_priori_checks(s), "lemma4.beta_relation", 2).status, Status::kPass);
  s.gains.sub2.beta = std::vector<double>{5.0 / 7.0, 7.0 / 5.0, 1.0};  // the paper's printed beta2
  const Check c = find(a_priori_checks(s), "lemma4.beta_relation", 2);
  EXPECT_EQ(c.status, Status::kFail);
  EXPECT_NEAR(*c.value, 2.0 / 3.0, 1e-12);  // |1 - 3| / 3
}

TEST(APriori, GainPositivity) {
  sim::Study s = base_study();
  auto c = a_priori_checks(s);
  EXPECT_EQ(find(c, "lemma4.gains_positive", 1).status, Status::kPass);
  EXPECT_EQ(find(c, "theorem5.filter_gains_positive", 2).status, Status::kPass);
  s.gains.sub1.l = {1.0, -0.5};
  s.gains.sub2.b = -1.0;
  c = a_priori_checks(s);
  EXPECT_EQ(find(c, "lemma4.gains_positive", 1).status, Status::kFail);
  EXPECT_EQ(*find(c, "lemma4.gains_positive", 1).value, -0.5);
  EXPECT_EQ(find(c, "theorem5.filter_gains_positive", 2).status, Status::kFail);
  EXPECT_EQ(*find(c, "theorem5.filter_gains_positive", 2).value, -1.0);
}

TEST(APriori, DisturbanceRateAgainstAc) {
  sim::Study s = base_study();
  auto c = a_priori_checks(s);
  const Check& c1 = find(c, "theorem5.a_c_covers_disturbance_rate", 1);
  EXPECT_EQ(c1.status, Status::kPass);
  EXPECT_NEAR(*c1.value, 0.2, 1e-15);  // A w = 0.1 * 2
  const Check& c2 = find(c, "theorem5.a_c_covers_disturbance_rate", 2);
  EXPECT_EQ(c2.status, Status::kPass);
  EXPECT_NEAR(*c2.value, 1.2 * 0.3 + 0.1 * 0.3, 1e-6);  // sup|f1| sup|d2'| + sup|f1'| sup|d2|
  s.d1 = model::Disturbance(model::SineDisturbance{0.0, 0.1, 10.0, 0.0});
  s.d2 = model::Disturbance(model::SineDisturbance{0.0, 0.3, 4.0, 0.0});
  c = a_priori_checks(s);
  EXPECT_EQ(find(c, "theorem5.a_c_covers_disturbance_rate", 1).status, Status::kFail);
  EXPECT_NEAR(*find(c, "theorem5.a_c_covers_disturbance_rate", 1).value, 1.0, 1e-15);
  EXPECT_EQ(find(c, "theorem5.a_c_covers_disturbance_rate", 2).status, Status::kFail);
  EXPECT_NEAR(*find(c, "theorem5.a_c_covers_disturbance_rate", 2).value, 1.2 * 1.2 + 0.1 * 0.3, 1e-6);
}

TEST(APriori, SlidingSurfaceConditionOnAb) {
  sim::Study s = base_study();
  auto c = a_priori_checks(s);
  EXPECT_EQ(find(c, "theorem5.a_b_covers_sliding_disturbance", 1).status, Status::kPass);
  EXPECT_NEAR(*find(c, "theorem5.a_b_covers_sliding_disturbance", 1).value, 0.22, 1e-15);
  EXPECT_NEAR(*find(c, "theorem5.a_b_covers_sliding_disturbance", 2).value, 0.36, 1e-6);
  EXPECT_EQ(find(c, "theorem5.a_b_certified_a_priori", 1).status, Status::kInfo);
  s.d1 = model::Disturbance(model::ConstantDisturbance{0.2});  // 2.2 * 0.2 = 0.44 > 0.3
  c = a_priori_checks(s);
  EXPECT_EQ(find(c, "theorem5.a_b_covers_sliding_disturbance", 1).status, Status::kFail);
  EXPECT_NEAR(*find(c, "theorem5.a_b_covers_sliding_disturbance", 1).value, 0.44, 1e-15);
}

TEST(APriori, Assumption2) {
  sim::Study s = base_study();
  auto c = a_priori_checks(s);
  EXPECT_EQ(find(c, "assumption2.f1_nonzero").status, Status::kPass);
  EXPECT_NEAR(*find(c, "assumption2.f1_nonzero").value, 0.8, 1e-6);
  EXPECT_EQ(find(c, "assumption2.f2_nonzero").status, Status::kInfo);  // f2 = 0.5 sin: reported
  model::SinusoidTarget t;
  t.c = {0.5, 0.0};
  t.amplitude = {1.0, 0.0};
  s.target = model::Target(t);  // f1 = 0.5 + sin t crosses zero
  c = a_priori_checks(s);
  EXPECT_EQ(find(c, "assumption2.f1_nonzero").status, Status::kFail);
  EXPECT_LT(*find(c, "assumption2.f1_nonzero").value, 1e-3);
}

TEST(APosteriori, PassingStudy) {
  const sim::Study s = base_study();
  const auto runs = posterior_runs(s, fast_options());
  ASSERT_EQ(runs.size(), 1u + 4u + 1u);  // nominal, constants at +-sup|d|, slope-limited
  const auto c = a_posteriori_checks(s, runs);
  for (int i : {1, 2}) {
    EXPECT_EQ(find(c, "theorem5.a_b_aposteriori", i).status, Status::kPass) << i;
    EXPECT_EQ(find(c, "theorem5.reaching_time", i).status, Status::kPass) << i;
    EXPECT_EQ(find(c, "theorem5.reaching_rate", i).status, Status::kPass) << i;
    EXPECT_EQ(find(c, "theorem5.finite_time_settling", i).status, Status::kPass) << i;
    // The residual band can only be explained (info) or not (warn): it never fails.
    EXPECT_EQ(find(c, "theorem5.residual_band", i).status, Status::kInfo) << i;
  }
  // On the surface tau_1r = -d1, so max b1 |tau_1r| is at least b1 sup|d1| = 0.22 (the constant
  // runs hold d1 = +-0.1) and the filter keeps it below a_1b here.
  EXPECT_GE(*find(c, "theorem5.a_b_aposteriori", 1).value, 0.22 - 1e-3);
  // The constant runs start with eps1(0) = 0.1: the reaching time is at most 0.1 / delta.
  EXPECT_GT(*find(c, "theorem5.reaching_time", 1).value, 0.0);
  EXPECT_LE(*find(c, "theorem5.reaching_time", 1).value, 0.1 + 1e-3);
}

TEST(APosteriori, DisturbanceBeyondTheFilterNeverReachesTheSurface) {
  // d1 = 2: the filter saturates at |tau_1r| = K1/b1 = 0.82 < 2, so eps1 = tau_1r + d1 stalls
  // above zero: never reached, b1 max|tau_1r| = K1 = 1.8 > a_1b, subsystem 1 never settles.
  sim::Study s = base_study();
  s.d1 = model::Disturbance(model::ConstantDisturbance{2.0});
  s.simulation.horizon = 10.0;
  Options o = fast_options();
  o.disturbance_extremes = false;
  const auto c = a_posteriori_checks(s, posterior_runs(s, o));
  EXPECT_EQ(find(c, "theorem5.reaching_time", 1).status, Status::kFail);
  EXPECT_FALSE(find(c, "theorem5.reaching_time", 1).value.has_value());
  EXPECT_EQ(find(c, "theorem5.a_b_aposteriori", 1).status, Status::kFail);
  EXPECT_NEAR(*find(c, "theorem5.a_b_aposteriori", 1).value, 1.8, 1e-3);
  EXPECT_EQ(find(c, "theorem5.reaching_rate", 1).status, Status::kFail);
  EXPECT_EQ(find(c, "theorem5.finite_time_settling", 1).status, Status::kFail);
}

TEST(APosteriori, PaperGainsLeaveSubsystemTwoUnsettled) {
  sim::Study s = base_study();
  s.gains.sub2.l = {1.0, 1.0, 1.0};
  Options o = fast_options();
  o.disturbance_extremes = false;
  const auto c = a_posteriori_checks(s, posterior_runs(s, o));
  EXPECT_EQ(find(c, "theorem5.finite_time_settling", 1).status, Status::kPass);
  EXPECT_EQ(find(c, "theorem5.finite_time_settling", 2).status, Status::kFail);
  EXPECT_EQ(find(c, "theorem5.residual_band", 2).status, Status::kWarn);
  // Not a sampling band: it is of the order of the error itself (the tolerance is 0.01).
  EXPECT_GT(*find(c, "theorem5.residual_band", 2).value, 100.0 * s.metrics.tolerance);
}

TEST(Evidence, StableAndMarginalChains) {
  sim::Study s = base_study();
  auto c = evidence_checks(s, fast_options());
  EXPECT_EQ(find(c, "evidence.linear_limit_hurwitz", 2).status, Status::kPass);
  EXPECT_EQ(find(c, "evidence.sphere_probe", 2).status, Status::kPass);
  const Check& fit = find(c, "evidence.homogeneity_fit", 2);
  EXPECT_EQ(fit.status, Status::kPass);
  EXPECT_NEAR(*fit.value, 2.0 / 7.0, 0.02);
  s.gains.sub2.l = {1.0, 1.0, 1.0};
  c = evidence_checks(s, fast_options());
  EXPECT_EQ(find(c, "evidence.linear_limit_hurwitz", 2).status, Status::kWarn);
  EXPECT_NEAR(*find(c, "evidence.linear_limit_hurwitz", 2).value, 0.0, 1e-9);
  s.gains.sub2.l = {1.0, -1.0, 1.0};
  c = evidence_checks(s, fast_options());
  EXPECT_EQ(find(c, "evidence.sphere_probe", 2).status, Status::kWarn);
  EXPECT_EQ(find(c, "evidence.homogeneity_fit", 2).status, Status::kWarn);  // nothing to fit
  EXPECT_FALSE(find(c, "evidence.homogeneity_fit", 2).value.has_value());
  EXPECT_EQ(find(c, "evidence.linear_limit_hurwitz", 2).status, Status::kWarn);
  EXPECT_GT(*find(c, "evidence.linear_limit_hurwitz", 2).value, 0.0);
}

TEST(Printed, ThePapersParametersContradictRelation7) {
  const sim::Study s = base_study();
  PrintedParameters p;
  p.alpha = 1.0;
  p.sub1 = {{1.0, 2.0}, {5.0 / 7.0, 7.0 / 5.0}};
  p.sub2 = {{1.0, 5.0 / 7.0, 3.0 / 7.0}, {5.0 / 7.0, 7.0 / 5.0, 1.0}};
  const auto c = printed_checks(s, p);
  EXPECT_EQ(find(c, "printed.alpha_as_k").status, Status::kFail);
  EXPECT_EQ(find(c, "printed.r", 1).status, Status::kFail);
  EXPECT_EQ(find(c, "printed.beta0_equals_r2", 1).status, Status::kFail);
  EXPECT_EQ(find(c, "printed.beta_relation", 1).status, Status::kPass);
  EXPECT_EQ(find(c, "printed.r", 2).status, Status::kPass);
  EXPECT_EQ(find(c, "printed.beta0_equals_r2", 2).status, Status::kPass);
  EXPECT_EQ(find(c, "printed.beta_relation", 2).status, Status::kFail);
  EXPECT_NEAR(*find(c, "printed.beta_relation", 2).value, 2.0 / 3.0, 1e-12);
}

TEST(Verify, VerdictCountsOnlyAPrioriAndAPosteriori) {
  sim::Study s = base_study();
  Options o = fast_options();
  o.printed.alpha = 1.0;  // a failing printed check must not decide the verdict
  const Verification v = verify(s, o);
  EXPECT_TRUE(v.report.passed());
  EXPECT_EQ(find(v.report.checks, "printed.alpha_as_k").status, Status::kFail);
  s.d1 = model::Disturbance(model::ConstantDisturbance{0.2});
  EXPECT_FALSE(verify(s, o).report.passed());
}

TEST(Verify, OptionDefaultsAreValidAndBadOnesAreNamed) {
  EXPECT_NO_THROW(validate(Options{}));
  Options o;
  o.dilations = {1.0};
  EXPECT_THROW(validate(o), InputError);
  o.dilations = {1.0, 2.0, 1.0};  // the fit needs distinct lambda
  try {
    validate(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("verify.dilations"), std::string::npos) << e.what();
  }
  o = Options{};
  o.probe_step = 0.0;
  EXPECT_THROW(validate(o), InputError);
}

TEST(Verify, AStudyThatCannotBeSimulatedStillGetsItsAPrioriReport) {
  // k = -0.7: the weight r_3 = 1 + 2k = -0.4 makes (8) undefined. Built in code (the loader
  // refuses it): the report lists the failing a priori condition, then the runs not made.
  sim::Study s = base_study();
  s.gains.set_k(-0.7);
  Verification v;
  ASSERT_NO_THROW(v = verify(s, fast_options()));
  EXPECT_FALSE(v.report.passed());
  EXPECT_EQ(find(v.report.checks, "lemma4.r_positive", 2).status, Status::kFail);
  const Check& runs = find(v.report.checks, "verify.runs_not_made");
  EXPECT_EQ(runs.status, Status::kFail);
  EXPECT_NE(runs.detail.find("controller.k"), std::string::npos) << runs.detail;
  EXPECT_TRUE(v.runs.empty());
}

TEST(APosteriori, ResidualBandIsMeasuredOnTheStudyGivenNotTheFirstRun) {
  // Monte Carlo hands one sample's runs at a time; here the only run is a corner of the box,
  // whose band differs from the study's own. The check must measure the study it was given.
  const sim::Study s = base_study();
  Options o = fast_options();
  o.initial_half_width = {2.0, 2.0, 2.0, 2.0, 2.0};
  o.disturbance_extremes = false;
  auto runs = posterior_runs(s, o);
  runs.erase(runs.begin());  // drop the nominal run: the first is now a corner
  const auto c = a_posteriori_checks(s, runs);
  const sim::RunSummary own = sim::simulate_as_in_batch(s);  // as the runs it is handed are made
  ASSERT_NE(runs.front().summary.sub[1].residual_band, own.sub[1].residual_band);
  EXPECT_EQ(*find(c, "theorem5.residual_band", 2).value, own.sub[1].residual_band);
  sim::Study half = s;
  half.simulation.control_period /= 2;
  char b[32];
  std::snprintf(b, sizeof b, "%.3g at half", sim::simulate_as_in_batch(half).sub[1].residual_band);
  EXPECT_NE(find(c, "theorem5.residual_band", 2).detail.find(b), std::string::npos)
      << find(c, "theorem5.residual_band", 2).detail;
}
}  // namespace
}  // namespace chaintune::verify

namespace chaintune::verify {
namespace {

// tolerance_unreachable against closed forms: a band b above the tolerance at the period h
// that scales as h^s needs the period h (tol / b)^(1/s); the same for the noise.
TEST(BandScaling, TheNeededPeriodAndNoiseFollowFromTheSlope) {
  sim::Study s = testing::paper_like(0.0, 0.0, 0.0);
  s.metrics.tolerance = 0.01;
  s.simulation.control_period = 2e-3;
  BandScaling b;
  for (auto& c : b.component) {
    c.band_at_period = 1e-4;
    c.band_at_noise = 1e-4;
    c.period_slope = 2.0;
    c.noise_slope = 0.5;
  }
  EXPECT_FALSE(tolerance_unreachable(s, b).has_value());
  b.component[1].band_at_period = 0.04;  // ut1: 4x the tolerance, slope 2 -> half the period
  auto why = tolerance_unreachable(s, b);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("ut1"), std::string::npos) << *why;
  EXPECT_NE(why->find("period below 0.001 s"), std::string::npos) << *why;
  b.component[1].band_at_period = 1e-4;
  b.study_noise = 1e-3;
  b.component[4].band_at_noise = 0.04;  // ut2: 4x the tolerance, slope 0.5 -> noise / 16
  why = tolerance_unreachable(s, b);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("ut2"), std::string::npos) << *why;
  EXPECT_NE(why->find("noise below 6.25e-05"), std::string::npos) << *why;
  // A band that does not shrink with the period (a design that does not converge) is not a
  // sampling limit: no line.
  b.study_noise = 0.0;
  b.component[4].band_at_noise = 1e-4;
  b.component[2].band_at_period = 2.5;
  b.component[2].period_slope = 0.01;
  EXPECT_FALSE(tolerance_unreachable(s, b).has_value());
}

// On a chain whose noise response is known: with the law's gains, noise on the first component
// enters the first component's band to first order (slope 1 = r_1), measured by the probes.
TEST(BandScaling, TheFirstComponentsNoiseSlopeIsItsWeight) {
  sim::Study s = testing::paper_like(0.0, 0.0, 0.0);
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  s.simulation.horizon = 20.0;
  s.simulation.control_period = 1e-3;
  const BandScaling b = band_scaling(s);
  EXPECT_EQ(b.component[0].predicted_noise_slope, 1.0);
  EXPECT_EQ(b.noise, 4e-4);  // the probe noise of a study without noise
  for (std::size_t j : {0u, 2u}) {
    EXPECT_GT(b.component[j].noise_slope, 0.5) << j;
    EXPECT_LT(b.component[j].noise_slope, 1.3) << j;
  }
  // The period's probes run without noise: their band is below the noisy one.
  EXPECT_LT(b.component[0].band_at_period, b.component[0].band_at_noise);
}

// Resident memory of this process at its peak so far (ctest runs each test in its own process).
long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// The band-scaling probes keep the running band, not the trajectory: on a 400 s horizon (six
// runs, the longest 1.6 million control samples) the peak resident memory grows by less than a
// logged trajectory of one run would take (about 300 MB when every sample was kept).
TEST(BandScaling, ItsMemoryDoesNotGrowWithTheHorizon) {
  sim::Study s = testing::paper_like(0.0, 0.0, 0.0);
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  s.simulation.horizon = 400.0;
  s.simulation.control_period = 1e-3;
  const long before = peak_rss_kib();
  const BandScaling b = band_scaling(s);
  EXPECT_LT(peak_rss_kib() - before, 20 * 1024);
  EXPECT_GT(b.component[0].band_at_period, 0.0);
}

// A stop reaches every run of the probes: each ends at its first stop check.
TEST(BandScaling, AStopEndsEveryProbeAtItsFirstCheck) {
  sim::Study s = testing::paper_like(0.0, 0.0, 0.0);
  s.simulation.horizon = 20000.0;  // hours of runs without the stop
  std::atomic<int> checks{0};
  (void)band_scaling(s, [&checks] {
    ++checks;
    return true;
  });
  EXPECT_GE(checks.load(), 1);
  EXPECT_LE(checks.load(), 12);  // six runs, about one check each
  // And verify as a whole: its a posteriori runs, probes and band scaling.
  checks = 0;
  (void)verify(s, Options{}, {}, [&checks] {
    ++checks;
    return true;
  });
  EXPECT_GE(checks.load(), 1);
  EXPECT_LE(checks.load(), 40);
}

}  // namespace
}  // namespace chaintune::verify
