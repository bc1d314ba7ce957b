// Theorem 5 controller (15)-(17): the algebra of the torques, the exact filter update (26),
// and the implicit sign discretisation.

#include "chaintune/control/theorem5.h"

#include <gtest/gtest.h>

#include "support/studies.h"

#include <cmath>

#include "chaintune/sim/simulator.h"

namespace chaintune::control {
namespace {

ControlInput make_input(double d1, double d2) {
  ControlInput in;
  in.ref = {0.3, -0.2, 1.1, 0.4, 0.25, -0.3, 0.15, 0.05};
  in.x.v = {0.8, 0.5, 0.2, 1.4, -0.3};
  in.z = model::to_error(in.x, in.ref);
  in.d1_true = d1;
  in.d2_true = d2;
  return in;
}

TEST(Theorem5Controller, NominalPartsAreTheLemma4LawsOnTheSubsystemStates) {
  Theorem5Controller c(Theorem5Gains::paper(), {});
  const ControlInput in = make_input(0.07, -0.12);
  auto run = c.clone();
  const ControlOutput out = run->sample(in);
  EXPECT_DOUBLE_EQ(out.tau1h, c.chain1().control(in.z.sub1()));
  EXPECT_DOUBLE_EQ(out.tau2h, c.chain2().control(in.z.sub2()));
}

// Largest residual of the error dynamics (11) and (14) along a simulated closed loop, from
// finite differences of error coordinates formed here from the plant state and the target
// (docs/model.md section 3), not by the library: over [t_k, t_{k+1}] the applied torque is held, so
// (x(t_{k+1}) - x(t_k)) / theta must equal the trapezoid mean of the right-hand side with the
// held torque, up to the trapezoid rule's O(theta^2).
std::array<double, 3> error_dynamics_residual(double theta) {
  sim::Study s = testing::paper_like();
  s.target = testing::paper_target(0.2);  // f2 with a mean, so xt3 = x3 f1 - f2 moves
  s.d2 = model::Disturbance(model::SineDisturbance{0.05, 0.3, 1.0, 0.0});
  s.simulation.horizon = 4.0;
  s.simulation.control_period = theta;
  s.simulation.substeps = 8;
  s.simulation.log_decimation = 1;
  sim::TrajectoryLog log;
  (void)sim::simulate(s, &log);
  struct Coordinates {
    double e2, ut1, ut2;
  };
  auto coordinates = [](const sim::TrajectoryRow& r) {
    const auto& f = r.ref;
    const double x3 = r.x.x3(), u1 = r.x.u1(), u2 = r.x.u2();
    return Coordinates{r.x.x2() - f.x2r, u1 - f.f1, u2 * f.f1 + x3 * f.df1 - f.df2};
  };
  std::array<double, 3> worst{};
  for (std::size_t k = 0; k + 2 < log.rows.size(); ++k) {
    const auto& a = log.rows[k];
    const auto& b = log.rows[k + 1];
    const Coordinates ca = coordinates(a), cb = coordinates(b);
    // (11): ut1' = tau1 - f1' + d1, with tau1 = a.tau1 held.
    const double rhs11 = a.tau1 + 0.5 * (-a.ref.df1 + a.d1 - b.ref.df1 + b.d1);
    // (14): ut2' = (tau2 + d2) f1 + 2 u2 f1' + x3 f1'' - f2'', with tau2 = a.tau2 held.
    auto g14 = [&](const sim::TrajectoryRow& r) {
      return (a.tau2 + r.d2) * r.ref.f1 + 2 * r.x.u2() * r.ref.df1 + r.x.x3() * r.ref.ddf1 -
             r.ref.ddf2;
    };
    // e2' = xt3 + x3 ut1 (the coupling term), with xt3 = x3 f1 - f2.
    auto g_e2 = [&](const sim::TrajectoryRow& r, const Coordinates& c) {
      return (r.x.x3() * r.ref.f1 - r.ref.f2) + r.x.x3() * c.ut1;
    };
    worst[0] = std::max(worst[0], std::fabs((cb.ut1 - ca.ut1) / theta - rhs11));
    worst[1] = std::max(worst[1], std::fabs((cb.ut2 - ca.ut2) / theta - 0.5 * (g14(a) + g14(b))));
    worst[2] = std::max(worst[2], std::fabs((cb.e2 - ca.e2) / theta - 0.5 * (g_e2(a, ca) + g_e2(b, cb))));
  }
  return worst;
}

TEST(Theorem5Controller, ErrorDynamics11And14HoldAlongTheClosedLoop) {
  // The residual is the trapezoid rule's error, O(theta^2): halving the period divides it by
  // about 4. A wrong term in (11), (14) or in the error coordinates would leave an O(1)
  // residual that does not shrink.
  const auto coarse = error_dynamics_residual(2e-3);
  const auto fine = error_dynamics_residual(1e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(fine[i], 1e-3) << "equation " << i;
    EXPECT_GT(coarse[i] / fine[i], 3.0) << "equation " << i << ": " << coarse[i] << " vs " << fine[i];
    EXPECT_LT(coarse[i] / fine[i], 5.0) << "equation " << i << ": " << coarse[i] << " vs " << fine[i];
  }
}

TEST(Theorem5Controller, FilterFollowsClosedForm26UnderConstantSign) {
  // With d1 large and positive, eps1 = tau1r + d1 > 0 for all time, so sgn = 1 and
  // tau1r(t) = -(K1 / b1)(1 - e^{-b1 t}) (26), exactly at the samples (exact ZOH update).
  const Theorem5Gains g = Theorem5Gains::paper();
  const double theta = 1e-3;
  Theorem5Controller proto(g, {theta, SignEstimate::kOracle, FilterSign::kExplicit});
  auto c = proto.clone();
  const ControlInput in = make_input(100.0, 0.0);
  for (int k = 0; k <= 3000; ++k) {
    const ControlOutput out = c->sample(in);
    const double t = k * theta;
    const double expected = -(g.sub1.K() / g.sub1.b) * (1.0 - std::exp(-g.sub1.b * t));
    ASSERT_NEAR(out.tau1r, expected, 1e-12) << "k = " << k;
  }
}

TEST(Theorem5Controller, FilterIsExactForANegativeOrZeroPole) {
  // Theorem 5 needs b > 0 (the verifier checks it), but a study built in code may run any b:
  // under a constant sign tau_r(t) = -(K/b)(1 - e^{-bt}) for b != 0 (growing for b < 0) and
  // -K t for b = 0, exactly at the samples.
  const double theta = 1e-3;
  for (double b : {-0.5, 0.0, 1e-14}) {
    Theorem5Gains g = Theorem5Gains::paper();
    g.sub1.b = b;
    Theorem5Controller proto(g, {theta, SignEstimate::kOracle, FilterSign::kExplicit});
    auto c = proto.clone();
    const ControlInput in = make_input(1e6, 0.0);  // eps1 > 0 throughout
    for (int k = 0; k <= 2000; ++k) {
      const double t = k * theta;
      const double expected = b == 0.0 ? -g.sub1.K() * t : -(g.sub1.K() / b) * -std::expm1(-b * t);
      const ControlOutput out = c->sample(in);
      ASSERT_NEAR(out.tau1r, expected, 1e-11 * (1.0 + std::fabs(expected))) << "b = " << b << ", k = " << k;
    }
  }
}

TEST(Theorem5Controller, ImplicitSignHoldsEpsOnTheSurfaceExplicitChatters) {
  // Constant d1: once reached, the implicit update makes eps1_{k+1} = 0 exactly (to rounding),
  // while the explicit one chatters: per period eps changes by -(1 - e^{-b theta}) tau_r - gain s
  // with tau_r ~ -d1 on the surface, so |eps| stays within gain + (1 - e^{-b theta}) |d1|.
  const Theorem5Gains g = Theorem5Gains::paper();
  const double theta = 1e-3, d1 = 0.1;
  const double gain = g.sub1.K() * -std::expm1(-g.sub1.b * theta) / g.sub1.b;
  for (FilterSign fs : {FilterSign::kImplicit, FilterSign::kExplicit}) {
    Theorem5Controller proto(g, {theta, SignEstimate::kOracle, fs});
    auto c = proto.clone();
    const ControlInput in = make_input(d1, 0.0);
    double late_max = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const ControlOutput out = c->sample(in);
      if (k > 1000) late_max = std::max(late_max, std::fabs(out.eps1));
    }
    if (fs == FilterSign::kImplicit) {
      EXPECT_LT(late_max, 1e-12);
    } else {
      EXPECT_GT(late_max, 0.25 * gain);
      EXPECT_LE(late_max, gain - std::expm1(-g.sub1.b * theta) * d1 + 1e-12);
    }
  }
}

TEST(Theorem5Controller, CloneStartsFromZeroFilterState) {
  Theorem5Controller proto(Theorem5Gains::paper(), {});
  auto a = proto.clone();
  const ControlInput in = make_input(1.0, 1.0);
  for (int k = 0; k < 10; ++k) (void)a->sample(in);
  auto b = a->clone();
  EXPECT_EQ(b->sample(in).tau1r, 0.0);
  EXPECT_NE(a->sample(in).tau1r, 0.0);
}

}  // namespace
}  // namespace chaintune::control
