// The integral sliding mode baseline (ism.h): on the surface h_i = 0 from the start, its relay
// averages to the disturbance it rejects (the equivalent control), and it chatters where the
// paper's filter does not.

#include "chaintune/control/ism.h"

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/sim/simulator.h"
#include "support/studies.h"

namespace chaintune::control {
namespace {

// The paper-like study with constant disturbances d1 = 0.3, d2 = 0.2 (inside K_i), logged at
// every sample.
sim::Study constant_disturbance_study(Law law) {
  sim::Study s = testing::paper_like();
  s.d1 = model::Disturbance(model::ConstantDisturbance{0.3});
  s.d2 = model::Disturbance(model::ConstantDisturbance{0.2});
  s.law = law;
  s.simulation.horizon = 30.0;
  s.simulation.log_decimation = 1;
  return s;
}

TEST(IntegralSlidingMode, SlidesOnTheIntegralSurfaceFromTheStart) {
  // h_1(t_k) - h_1(t_{k-1}) = theta tau1r + int d1 + int (f1'(t_{k-1}) - f1') over the period,
  // and h(0) = 0 with a relay of size K: |h_1| <= theta (K_1 + |d1|) + theta^2 sup|f1''| / 2
  // at every sample, not only after some reaching phase.
  const sim::Study s = constant_disturbance_study(Law::kIntegralSlidingMode);
  sim::TrajectoryLog log;
  const sim::RunSummary r = sim::simulate(s, &log);
  ASSERT_FALSE(r.diverged);
  const double theta = s.simulation.control_period;
  const double bound1 = theta * (s.gains.sub1.K() + 0.3) + theta * theta * 0.05 / 2.0;
  double max_h1 = 0.0, integral_v = 0.0;
  for (const auto& row : log.rows) {
    max_h1 = std::max(max_h1, std::fabs(row.u.eps1));
    // h_1 rebuilt from the logged states: ut1(t_k) - ut1(0) - sum of theta v_2 over the periods
    // before, with v_2 = tau1h the nominal part the controller held.
    // (The final row repeats the last held output: no sample is taken at T.)
    const double h = row.z.ut1 - log.rows.front().z.ut1 - integral_v;
    if (row.t < s.simulation.horizon) {
      EXPECT_NEAR(row.u.eps1, h, 1e-9) << "t = " << row.t;
    }
    integral_v += theta * row.u.tau1h;
  }
  EXPECT_LE(max_h1, bound1 * (1.0 + 1e-9));
  EXPECT_GT(max_h1, 0.25 * bound1);  // it does switch at the sampling rate
}

TEST(IntegralSlidingMode, RelayAveragesToMinusTheDisturbance) {
  // Equivalent control: over a window the relay's mean is -d1 (subsystem 1) and -f1 d2
  // (subsystem 2, eps2 = tau2r + f1 d2 (31)), to within 2 theta (K + |d|) / window.
  const sim::Study s = constant_disturbance_study(Law::kIntegralSlidingMode);
  sim::TrajectoryLog log;
  (void)sim::simulate(s, &log);
  double sum1 = 0.0, sum2 = 0.0;
  int n = 0;
  for (const auto& row : log.rows) {
    if (row.t < 20.0 || row.t >= 30.0) continue;
    sum1 += row.u.tau1r + 0.3;
    sum2 += row.u.tau2r + row.ref.f1 * 0.2;
    ++n;
  }
  ASSERT_EQ(n, 10000);
  EXPECT_NEAR(sum1 / n, 0.0, 2e-3 * (s.gains.sub1.K() + 0.3) / 10.0 + 1e-4);
  EXPECT_NEAR(sum2 / n, 0.0, 2e-3 * (s.gains.sub2.K() + 0.3) / 10.0 + 1e-4);
}

TEST(IntegralSlidingMode, ChattersWhereTheFilteredLawDoesNot) {
  // The relay switches the applied torque by up to 2 K_i every period; the filter of (16), (17)
  // makes tau_ir continuous (Remark 6). Same study, same gains. (Subsystem 2 is not compared:
  // the last stage of its Lemma 4 chain, exponent 1/9, is nearly a relay itself and chatters
  // under sampling with either switching part; see docs/results.md, "Baselines".)
  const sim::RunSummary ism = sim::simulate(constant_disturbance_study(Law::kIntegralSlidingMode));
  const sim::RunSummary filtered = sim::simulate(constant_disturbance_study(Law::kTheorem5));
  EXPECT_GT(ism.sub[0].torque_variation, 20.0 * filtered.sub[0].torque_variation);
  // Both reject the disturbance: subsystem 1 settles under either law.
  EXPECT_TRUE(ism.sub[0].settling_time.has_value());
  EXPECT_TRUE(filtered.sub[0].settling_time.has_value());
  // A law without a filter has no switching gains for the metrics.
  EXPECT_FALSE(ism.sub[0].switching.has_value());
}

TEST(IntegralSlidingMode, CloneStartsAFreshSurface) {
  IntegralSlidingModeController proto(Theorem5Gains::paper(), {});
  ControlInput in;
  in.ref.f1 = 1.0;
  in.z.ut1 = 0.5;
  auto a = proto.clone();
  (void)a->sample(in);
  in.z.ut1 = 0.7;  // h_1 = 0.2 - theta v_2
  EXPECT_GT(a->sample(in).eps1, 0.1);
  auto b = a->clone();
  EXPECT_EQ(b->sample(in).eps1, 0.0);  // h(0) = 0 again
}

}  // namespace
}  // namespace chaintune::control
