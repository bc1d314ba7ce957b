// Theorem 5 controller (15)-(17): the algebra of the torques, the exact filter update (26),
// and the implicit sign discretisation.

#include "chaintune/control/theorem5.h"

#include <gtest/gtest.h>

#include <cmath>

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

TEST(Theorem5Controller, TorquesCancelTheTargetTermsOf14) {
  Theorem5Controller c(Theorem5Gains::paper(), {});
  const double d1 = 0.07, d2 = -0.12;
  const ControlInput in = make_input(d1, d2);
  auto run = c.clone();
  const ControlOutput out = run->sample(in);
  const auto& r = in.ref;
  // (11): ut1' = tau1 - f1' + d1 must equal v_2 + tau1r + d1 (20).
  EXPECT_NEAR(out.tau1 - r.df1 + d1, out.tau1h + out.tau1r + d1, 1e-14);
  // (14): ut2' = (tau2 + d2) f1 + 2 u2 f1' + x3 f1'' - f2'' must equal v_3 + tau2r + f1 d2 (29).
  const double ut2_dot = (out.tau2 + d2) * r.f1 + 2 * in.x.u2() * r.df1 + in.x.x3() * r.ddf1 - r.ddf2;
  EXPECT_NEAR(ut2_dot, out.tau2h + out.tau2r + r.f1 * d2, 1e-14);
  // The nominal parts are the Lemma 4 laws on the subsystem states.
  EXPECT_DOUBLE_EQ(out.tau1h, c.chain1().control(in.z.sub1()));
  EXPECT_DOUBLE_EQ(out.tau2h, c.chain2().control(in.z.sub2()));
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
