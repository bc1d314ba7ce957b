// Remark 7's implementable sign estimate in the closed loop, on both subsystems: it lags the
// exact eps by one period, and with the implicit filter sign (delay accounted for) it holds eps
// on the surface as the oracle does, instead of chattering at the scale theta K.

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/sim/simulator.h"

namespace chaintune::sim {
namespace {

// Constant-velocity target and constant disturbances: over a period the held torque then
// reproduces eps exactly (no target or disturbance variation inside the period), so the only
// error left in Remark 7's estimate is its one-period delay.
Study constant_scenario() {
  Study s;
  s.target = model::Target(model::ConstantVelocityTarget{{0.0, 0.0}, {1.0, 0.0}});
  s.d1 = model::Disturbance(model::ConstantDisturbance{0.1});
  s.d2 = model::Disturbance(model::ConstantDisturbance{-0.15});
  s.gains.sub2.l = {1.0, 2.0, 3.0};
  s.simulation.horizon = 20.0;
  s.simulation.log_decimation = 1;
  s.simulation.sign_estimate = control::SignEstimate::kRemark7;
  return s;
}

// max |eps_i| (exact, (22) and (31)) over t >= t0.
std::array<double, 2> late_eps(const TrajectoryLog& log, double t0) {
  std::array<double, 2> m{};
  for (const auto& r : log.rows)
    if (r.t >= t0) {
      m[0] = std::max(m[0], std::fabs(r.eps1));
      m[1] = std::max(m[1], std::fabs(r.eps2));
    }
  return m;
}

TEST(Remark7, ImplicitSignHoldsEpsOnBothSurfacesUnderConstantDisturbance) {
  const double theta = 1e-3;
  const auto g = control::Theorem5Gains::paper();
  const std::array<double, 2> k_theta = {g.sub1.K() * theta, g.sub2.K() * theta};
  std::array<std::array<double, 2>, 3> band{};
  int j = 0;
  for (auto [se, fs] : {std::pair{control::SignEstimate::kRemark7, control::FilterSign::kImplicit},
                        std::pair{control::SignEstimate::kOracle, control::FilterSign::kImplicit},
                        std::pair{control::SignEstimate::kRemark7, control::FilterSign::kExplicit}}) {
    Study s = constant_scenario();
    s.simulation.sign_estimate = se;
    s.simulation.filter_sign = fs;
    TrajectoryLog log;
    const RunSummary r = simulate(s, &log);
    ASSERT_TRUE(r.sub[0].reaching_time && r.sub[1].reaching_time);
    ASSERT_LT(std::max(*r.sub[0].reaching_time, *r.sub[1].reaching_time), 5.0);
    band[j++] = late_eps(log, 10.0);
  }
  for (int i = 0; i < 2; ++i) {
    // Remark 7 + implicit: the estimate plus the last filter step is eps(t_k) exactly here, so
    // eps stays at zero up to rounding in ut differences (1e-16 / theta per unit of ut): far
    // below 1% of theta K.
    EXPECT_LT(band[0][i], 1e-2 * k_theta[i]) << "subsystem " << i + 1;
    EXPECT_LT(band[1][i], 1e-2 * k_theta[i]) << "subsystem " << i + 1;  // the oracle, likewise
    // Remark 7 + explicit chatters at the scale of theta K (one switching step).
    EXPECT_GT(band[2][i], 0.25 * k_theta[i]) << "subsystem " << i + 1;
  }
}

TEST(Remark7, EstimateOfSubsystemTwoIsTheMeanOfEpsOverThePeriod) {
  // (h_2(t_k) - h_2(t_{k-1})) / theta = mean of eps2 over [t_{k-1}, t_k]. With a
  // constant-velocity target (f1 = 1, f1' = f1'' = f2'' = 0) the held torque gives
  // ut2' = v3_{k-1} + tau2r_{k-1} + f1 d2(t) on the period (14), so the estimate is
  // tau2r_{k-1} + the mean of f1 d2, and the exact eps2(t_{k-1}) = tau2r_{k-1} + f1 d2(t_{k-1})
  // differs from it by at most theta/2 f1 sup|d2'| (plus rounding of ut differences / theta).
  Study s = constant_scenario();
  s.d2 = model::Disturbance(model::SineDisturbance{0.0, 0.2, 1.5, 0.4});
  TrajectoryLog log;
  (void)simulate(s, &log);
  const double theta = s.simulation.control_period;
  const double bound = theta / 2 * 1.0 * (0.2 * 1.5) + 1e-9;
  double worst = 0.0;
  for (std::size_t k = 2; k + 1 < log.rows.size(); ++k)
    worst = std::max(worst, std::fabs(log.rows[k].u.eps2 - log.rows[k - 1].eps2));
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);
}

}  // namespace
}  // namespace chaintune::sim
