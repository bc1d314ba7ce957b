// Error coordinates and the unicycle change of coordinates (docs/model.md sections 3, 8).

#include "chaintune/model/plant.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chaintune::model {
namespace {

TEST(ErrorCoordinates, RoundTripThroughPlantState) {
  const TargetSample r{0.3, -0.2, 1.1, 0.4, 0.25, -0.3, 0.15, 0.05};
  const ErrorState z{2.5, 6.0, 2.0, -2.0, 0.7};
  const ErrorState back = to_error(from_error(z, r), r);
  EXPECT_NEAR(back.e1, z.e1, 1e-14);
  EXPECT_NEAR(back.ut1, z.ut1, 1e-14);
  EXPECT_NEAR(back.e2, z.e2, 1e-14);
  EXPECT_NEAR(back.xt3, z.xt3, 1e-14);
  EXPECT_NEAR(back.ut2, z.ut2, 1e-14);
}

TEST(Unicycle, RoundTripThroughChainedForm) {
  for (double theta : {-1.2, -0.3, 0.0, 0.8, 1.5}) {
    const UnicycleState q{1.0, -2.0, theta, 0.7, -0.4};
    const UnicycleState b = unicycle_from_chained(chained_from_unicycle(q));
    EXPECT_NEAR(b.x, q.x, 1e-14);
    EXPECT_NEAR(b.y, q.y, 1e-14);
    EXPECT_NEAR(b.theta, q.theta, 1e-14);
    EXPECT_NEAR(b.v, q.v, 1e-12);
    EXPECT_NEAR(b.w, q.w, 1e-12);
  }
}

TEST(Unicycle, KinematicsBecomeTheFirstThreeLinesOf1) {
  // Advance the unicycle x' = v cos, y' = v sin, theta' = w by a small step (v, w constant) and
  // compare the change of (x1, x2, x3) with (u1, x3 u1, u2) of the mapped state.
  const UnicycleState q{0.0, 0.0, 0.6, 1.3, 0.5};
  const double h = 1e-6;
  UnicycleState q2 = q;
  // Exact arc: theta(t) = theta + w t.
  q2.theta = q.theta + q.w * h;
  q2.x = q.x + q.v / q.w * (std::sin(q2.theta) - std::sin(q.theta));
  q2.y = q.y - q.v / q.w * (std::cos(q2.theta) - std::cos(q.theta));
  const PlantState a = chained_from_unicycle(q), b = chained_from_unicycle(q2);
  EXPECT_NEAR((b.x1() - a.x1()) / h, a.u1(), 1e-5);
  EXPECT_NEAR((b.x2() - a.x2()) / h, a.x3() * a.u1(), 1e-5);
  EXPECT_NEAR((b.x3() - a.x3()) / h, a.u2(), 1e-5);
}

}  // namespace
}  // namespace chaintune::model
