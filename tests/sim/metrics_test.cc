#include "chaintune/sim/metrics.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace chaintune::sim
