#include "chaintune/sim/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "chaintune/sim/lanes.h"
#include "chaintune/sim/simulator.h"
#include "support/studies.h"

namespace chaintune::sim {
namespace {

TEST(SettlingTracker, InterpolatesTheLastEntryIntoTheBand) {
  // |z| = 1 - t sampled every 0.3 s crosses tol = 0.5 at exactly t = 0.5.
  SettlingTracker s(0.5);
  for (int k = 0; k <= 10; ++k) s.add(0.3 * k, std::max(0.0, 1.0 - 0.3 * k));
  ASSERT_TRUE(s.settling_time());
  EXPECT_NEAR(*s.settling_time(), 0.5, 1e-15);
}

TEST(SettlingTracker, LeavingTheBandAgainResetsAndEndingOutsideCensors) {
  SettlingTracker s(0.1);
  const double norms[] = {1.0, 0.05, 0.05, 0.5, 0.2, 0.0};
  for (int k = 0; k < 6; ++k) s.add(k, norms[k]);
  // Last entry: between t = 4 (0.2) and t = 5 (0.0): 4 + (0.2 - 0.1) / 0.2 = 4.5.
  EXPECT_NEAR(*s.settling_time(), 4.5, 1e-15);
  s.add(6.0, 0.3);
  EXPECT_FALSE(s.settling_time().has_value());
}

TEST(SettlingTracker, InsideFromTheStartSettlesAtZero) {
  SettlingTracker s(1.0);
  s.add(0.0, 0.5);
  s.add(1.0, 0.2);
  EXPECT_EQ(*s.settling_time(), 0.0);
}

// The dwell rule on constructed signals: |z| sampled every 0.01 s on [0, 10] s, tolerance
// 0.1, a confirming dwell of 1 s.
SettlingTracker track(const std::function<double(double)>& norm) {
  SettlingTracker s(0.1);
  for (int k = 0; k <= 1000; ++k) s.add(0.01 * k, norm(0.01 * k));
  return s;
}

TEST(DwellRule, ADipIntoTheBandNearTheHorizonIsNotSettled) {
  // Outside until 9.5 s, inside for the last half second: inside at the horizon (the old rule
  // said "settled at 9.5 s"), but not for the dwell.
  const SettlingTracker s = track([](double t) { return t < 9.5 ? 0.3 : 0.05; });
  ASSERT_TRUE(s.settling_time());
  EXPECT_NEAR(*s.settling_time(), 9.5, 0.01);
  EXPECT_FALSE(s.confirmed_settling_time(10.0, 1.0));
  EXPECT_TRUE(s.confirmed_settling_time(10.0, 0.4)) << "a shorter dwell confirms it";
}

TEST(DwellRule, ALateButGenuineSettleIsSettledAtItsEntry) {
  // Decays through the band at 8.5 s and stays: entered 1.5 s before the horizon.
  const SettlingTracker s = track([](double t) { return 0.1 * std::exp(-(t - 8.5)); });
  ASSERT_TRUE(s.confirmed_settling_time(10.0, 1.0));
  EXPECT_NEAR(*s.confirmed_settling_time(10.0, 1.0), 8.5, 1e-9);
  EXPECT_FALSE(s.confirmed_settling_time(10.0, 2.0)) << "a dwell longer than the time inside refuses it";
}

TEST(DwellRule, AChatterAtTheBandEdgeIsNotSettled) {
  // Around the tolerance, in and out every sample, ending inside: the last sample outside is at
  // 9.99 s, within any dwell.
  const SettlingTracker s = track([](double t) { return std::lround(t / 0.01) % 2 == 0 ? 0.099 : 0.101; });
  ASSERT_TRUE(s.settling_time());
  EXPECT_GT(*s.settling_time(), 9.98);
  EXPECT_FALSE(s.confirmed_settling_time(10.0, 0.005 + 0.01));
  EXPECT_FALSE(s.confirmed_settling_time(10.0, 1.0));
}

TEST(DwellRule, SettledAndResidualBandWithinTheToleranceNeverDisagree) {
  // On closed-loop runs of both engines, periods, tolerances and both subsystems: with the
  // default dwell (the residual window) a subsystem is settled exactly when its residual band is
  // within the tolerance, and otherwise its reason says which way it failed.
  int late = 0, outside = 0, settled = 0;
  for (int i = 0; i < 24; ++i) {
    Study s = testing::paper_like(0.1, 0.3, 0.3);
    s.simulation.horizon = 12.0;
    s.simulation.control_period = i % 3 == 0 ? 0.002 : 0.001;
    s.metrics.tolerance = 0.004 + 0.002 * (i % 8);
    s.gains.sub2.l = {1.0 + 0.05 * i, 2.0, 3.0};
    s.simulation.engine = i % 2 == 0 ? Engine::kScalar : Engine::kLanes;
    const RunSummary r = simulate(s);
    for (std::size_t k = 0; k < 2; ++k) {
      const SubsystemMetrics& m = r.sub[k];
      SCOPED_TRACE("run " + std::to_string(i) + ", subsystem " + std::to_string(k + 1));
      EXPECT_EQ(m.settling_time.has_value(), m.residual_band <= s.metrics.tolerance);
      if (m.settling_time) {
        ++settled;
        EXPECT_EQ(m.not_settled, NotSettled::kNone);
      } else if (m.not_settled == NotSettled::kEnteredTooLate) {
        ++late;
        ASSERT_TRUE(m.unconfirmed_entry);
        EXPECT_GT(*m.unconfirmed_entry, (1.0 - s.metrics.residual_window) * s.simulation.horizon -
                                            s.simulation.control_period);
      } else {
        ++outside;
        EXPECT_EQ(m.not_settled, NotSettled::kOutsideAtHorizon);
      }
    }
  }
  // The set covers all three outcomes (else the test says nothing about one of them).
  EXPECT_GT(settled, 0);
  EXPECT_GT(late, 0);
  EXPECT_GT(outside, 0);
  // An explicit dwell in seconds: a longer one can only turn settled runs into unconfirmed ones.
  Study s = testing::paper_like(0.1, 0.3, 0.3);
  s.simulation.horizon = 12.0;
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  const RunSummary base = simulate(s);
  s.metrics.dwell_seconds = 6.0;
  const RunSummary longer = simulate(s);
  for (std::size_t k = 0; k < 2; ++k)
    if (longer.sub[k].settling_time) {
      EXPECT_EQ(base.sub[k].settling_time, longer.sub[k].settling_time);
    }
}

}  // namespace
}  // namespace chaintune::sim
