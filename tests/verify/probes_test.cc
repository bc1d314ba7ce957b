// The sphere probe on chains known to be stable and unstable, and the Ceres power-law fit on
// synthetic data with a known exponent.

#include "chaintune/verify/probes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chaintune::verify {
namespace {

const double kK = -2.0 / 7.0;

sim::ChainRunOptions probe_options() {
  sim::ChainRunOptions o;
  o.step = 2e-3;
  o.horizon = 40.0;
  o.tolerance = 1e-3;
  return o;
}

TEST(SpherePoints, LieOnTheHomogeneousUnitSphere) {
  for (std::size_t n : {2u, 3u, 4u}) {
    const control::Lemma4Chain chain(kK > -1.0 / n ? kK : -0.2, std::vector<double>(n, 1.0),
                                     control::Lemma4Chain::beta_from_relation(n, kK > -1.0 / n ? kK : -0.2));
    const auto pts = homogeneous_sphere_points(chain, 12);
    ASSERT_EQ(pts.size(), 12u);
    for (const auto& p : pts) EXPECT_NEAR(sim::homogeneous_norm(chain, p), 1.0, 1e-12);
    EXPECT_NE(pts[0], pts[1]);
  }
}

TEST(SphereProbe, StableChainSettlesFromEveryPoint) {
  const control::Lemma4Chain chain(kK, {1.0, 2.0, 3.0}, control::Lemma4Chain::beta_from_relation(3, kK));
  const SphereProbe p = probe_sphere(chain, homogeneous_sphere_points(chain, 12), probe_options());
  EXPECT_EQ(p.points, 12);
  EXPECT_EQ(p.settled, 12);
  ASSERT_TRUE(p.worst_settling_time);
  EXPECT_GT(*p.worst_settling_time, 0.0);
  EXPECT_LT(*p.worst_settling_time, 40.0);
}

TEST(SphereProbe, NegativeGainChainDoesNotSettle) {
  const control::Lemma4Chain chain(kK, {1.0, -1.0, 1.0}, control::Lemma4Chain::beta_from_relation(3, kK));
  const SphereProbe p = probe_sphere(chain, homogeneous_sphere_points(chain, 12), probe_options());
  EXPECT_LT(p.settled, p.points);
  EXPECT_FALSE(p.worst_point.empty());
}

TEST(PowerFit, RecoversAKnownExponent) {
  const std::vector<double> lambda = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0};
  std::vector<double> t;
  for (double l : lambda) t.push_back(3.0 * std::pow(l, 0.2857));
  PowerFit f = fit_power_law(lambda, t);
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.p, 0.2857, 1e-8);
  EXPECT_NEAR(f.c, 3.0, 1e-8);
  // +-1% multiplicative perturbations move the exponent by at most about
  // 0.02 / (log 8 - log 0.25) ~ 0.006.
  const double wiggle[] = {1.01, 0.99, 1.0, 1.01, 0.99, 1.0};
  for (std::size_t i = 0; i < t.size(); ++i) t[i] *= wiggle[i];
  f = fit_power_law(lambda, t);
  EXPECT_NEAR(f.p, 0.2857, 0.006);
  EXPECT_GT(f.rms_relative, 0.0);
}

TEST(HomogeneityFit, SettlingTimesOfAStableChainScaleWithExponentMinusK) {
  const control::Lemma4Chain chain(kK, {1.0, 2.0, 3.0}, control::Lemma4Chain::beta_from_relation(3, kK));
  const auto z0 = homogeneous_sphere_points(chain, 4)[1];
  const std::vector<double> lambdas = {0.5, 1.0, 2.0};
  const auto times = dilation_settling_times(chain, z0, lambdas, probe_options());
  std::vector<double> t;
  for (const auto& x : times) {
    ASSERT_TRUE(x.has_value());
    t.push_back(*x);
  }
  EXPECT_NEAR(fit_power_law(lambdas, t).p, -kK, 0.02);
}

}  // namespace
}  // namespace chaintune::verify
