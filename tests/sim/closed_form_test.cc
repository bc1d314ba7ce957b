// The run metrics against closed forms, with open-loop laws whose torque is known: ITAE,
// energy, total variation, the saturated fraction; and metrics measured against the gains of
// the controller that ran, not those of the study.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "chaintune/sim/simulator.h"

namespace chaintune::sim {
namespace {

// tau1 = A sin(2 pi t / P), tau2 = 0: no feedback, no switching part.
class SineLaw final : public control::Controller {
 public:
  SineLaw(double amplitude, double period) : a_(amplitude), p_(period) {}
  [[nodiscard]] std::unique_ptr<Controller> clone() const override {
    return std::make_unique<SineLaw>(*this);
  }
  control::ControlOutput sample(const control::ControlInput& in) override { return law(in); }
  [[nodiscard]] std::size_t continuous_states() const override { return 0; }
  control::ControlOutput continuous(const control::ControlInput& in, std::span<const double>,
                                    std::span<double>) const override {
    return law(in);
  }

 private:
  [[nodiscard]] control::ControlOutput law(const control::ControlInput& in) const {
    control::ControlOutput out;
    out.tau1 = a_ * std::sin(2.0 * std::numbers::pi * in.t / p_);
    return out;
  }
  double a_, p_;
};

// Constant-velocity target f = (1, 0), no disturbance: with zero torque the errors stay put.
Study still_scenario() {
  Study s;
  s.target = model::Target(model::ConstantVelocityTarget{{0.0, 0.0}, {1.0, 0.0}});
  s.initial = {1.0, 0.0, 0.0, 0.0, 0.0};
  s.simulation.horizon = 12.0;
  return s;
}

TEST(ClosedForm, ItaeOfAConstantErrorIsTSquaredOverTwo) {
  // tau = 0, ut1 = 0: e1 = 1 for all t, |z|_1 = 1 on subsystem 1 and 0 on subsystem 2, so
  // ITAE_1 = int_0^T t dt = T^2 / 2. The metric integrates by the left rectangle rule over
  // the samples, whose error is at most T theta / 2.
  const Study s = still_scenario();
  const RunSummary r = simulate(s, SineLaw(0.0, 1.0));
  const double T = s.simulation.horizon, theta = s.simulation.control_period;
  EXPECT_NEAR(r.sub[0].itae, T * T / 2, T * theta / 2 + 1e-9);
  EXPECT_EQ(r.sub[1].itae, 0.0);
  EXPECT_FALSE(r.sub[0].settling_time.has_value());  // |z| = 1 > tolerance throughout
  EXPECT_EQ(r.sub[0].energy, 0.0);
  EXPECT_EQ(r.sub[0].torque_variation, 0.0);
}

TEST(ClosedForm, EnergyAndTotalVariationOfASineTorque) {
  // tau1 = A sin(2 pi t / P) over whole periods: int tau^2 dt = A^2 T / 2, and the total
  // variation is 4 A per period. Sampled at M = P / theta points (M divisible by 4, so the
  // extremes are samples) the energy sum is exact (sum_k sin^2(2 pi k / M) = M / 2 for M > 2);
  // the variation counts the steps between the held values t_0 .. t_{N-1}, so it misses the
  // last return to zero, A sin(2 pi / M).
  const Study s = still_scenario();
  const double A = 0.8, P = 1.2;
  const RunSummary r = simulate(s, SineLaw(A, P));
  const double T = s.simulation.horizon;
  EXPECT_NEAR(r.sub[0].energy, A * A * T / 2, 1e-9);
  const double M = P / s.simulation.control_period;
  EXPECT_NEAR(r.sub[0].torque_variation, 4 * A * T / P - A * std::sin(2 * std::numbers::pi / M),
              1e-9);
  EXPECT_NEAR(r.sub[0].peak_torque, A, 1e-12);
  EXPECT_EQ(r.sub[1].energy, 0.0);
}

TEST(ClosedForm, SaturatedFractionOfASineAtHalfItsAmplitude) {
  // With tau_max = A / 2, |A sin| >= A / 2 on 2/3 of each period; on M samples per period the
  // count differs from 2M/3 by at most the two end samples of each of the two arcs: 2 / M.
  Study s = still_scenario();
  const double A = 0.8, P = 1.2;
  s.tau_max = {A / 2, 1.0};
  const RunSummary r = simulate(s, SineLaw(A, P));
  const double M = P / s.simulation.control_period;
  EXPECT_NEAR(r.sub[0].saturated_fraction, 2.0 / 3.0, 2.0 / M);
  EXPECT_EQ(r.sub[1].saturated_fraction, 0.0);  // tau2 = 0 never reaches its limit
  // What saturation changes: the energy of the clipped sine. Where |sin| < 1/2 (phases within
  // pi/6 of 0 and pi) int A^2 sin^2 = A^2 T (1/6 - sqrt(3)/(4 pi)); elsewhere (A/2)^2 on 2/3 of
  // the time: A^2 T (1/3 - sqrt(3)/(4 pi)) in all, against A^2 T / 2 unclipped. The samples
  // approximate the integral to O(1/M).
  const double T = s.simulation.horizon;
  const double clipped = A * A * T * (1.0 / 3.0 - std::sqrt(3.0) / (4.0 * std::numbers::pi));
  EXPECT_NEAR(r.sub[0].energy, clipped, 4.0 * A * A * T / M);
}

TEST(ClosedForm, ReachingMarginOfADisturbanceBeyondTheFilter) {
  // d1 = 2 > K1/b1: eps1 = tau1r + 2 > 0 throughout, so the sign is +1 and the sampled filter
  // is exact at the samples, tau1r(t_k) = -(K/b)(1 - e^{-b t_k}) (26). The margin
  // |eps(0)| - delta t - |eps(t)| first rises (while K e^{-bt} > delta) and then falls, so its
  // minimum is at the end: 2 - delta T - (2 - (K/b)(1 - e^{-bT})). The final sample carries the
  // last period's tau1r, one filter step (at most K theta) from tau1r(T).
  Study s = still_scenario();
  s.simulation.horizon = 10.0;
  s.d1 = model::Disturbance(model::ConstantDisturbance{2.0});
  const RunSummary r = simulate(s);
  const auto& g = s.gains.sub1;
  const double T = s.simulation.horizon, theta = s.simulation.control_period;
  ASSERT_FALSE(r.sub[0].reaching_time.has_value());
  const double expected = 2.0 - g.delta * T - (2.0 - (g.K() / g.b) * (1.0 - std::exp(-g.b * T)));
  EXPECT_NEAR(r.sub[0].reaching_margin, expected, g.K() * theta + 1e-9);
  EXPECT_NEAR(r.sub[0].eps0, 2.0, 1e-15);
}

TEST(Metrics, ComeFromTheControllerThatRanNotTheStudy) {
  Study s = still_scenario();
  s.simulation.horizon = 2.0;
  control::Theorem5Gains other = s.gains;
  other.sub1.a_b = 2.0;
  other.sub1.delta = 3.0;
  other.sub2.b = 4.0;
  const control::Theorem5Controller c(other, s.controller_options());
  const RunSummary r = simulate(s, c);
  const double band = s.metrics.sliding_band_periods * s.simulation.control_period;
  EXPECT_DOUBLE_EQ(r.sub[0].sliding_band, band * other.sub1.K());
  EXPECT_NE(other.sub1.K(), s.gains.sub1.K());
  ASSERT_TRUE(r.sub[0].switching && r.sub[1].switching);
  EXPECT_EQ(r.sub[0].switching->delta, 3.0);
  EXPECT_EQ(r.sub[1].switching->b, 4.0);
  // A law without a switching part has no sliding band to reach.
  const RunSummary open = simulate(s, SineLaw(0.1, 1.0));
  EXPECT_FALSE(open.sub[0].switching.has_value());
  EXPECT_FALSE(open.sub[0].reaching_time.has_value());
  EXPECT_EQ(open.sub[0].sliding_band, 0.0);
}

}  // namespace
}  // namespace chaintune::sim
