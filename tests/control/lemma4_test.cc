// Lemma 4 chain (6)-(8) against independent truth: rational beta from (7), the closed-form
// linear law at k = 0, exact homogeneity of the law, the matrix exponential, the homogeneity
// scaling of settling time and the bang-bang minimum-time bound.

#include "chaintune/control/lemma4.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "chaintune/core/error.h"
#include "chaintune/sim/nominal_chain.h"

namespace chaintune::control {
namespace {

TEST(Lemma4Chain, BetaFromRelationMatchesHandComputedRationals) {
  // k = -2/7: r = (1, 5/7, 3/7, 1/7); beta0 = 5/7, (beta1+1) 5/7 = 12/7 -> beta1 = 7/5,
  // (beta2+1) 3/7 = (12/5)(5/7) = 12/7 -> beta2 = 3.
  const auto beta = Lemma4Chain::beta_from_relation(3, -2.0 / 7.0);
  ASSERT_EQ(beta.size(), 3u);
  EXPECT_NEAR(beta[0], 5.0 / 7.0, 1e-15);
  EXPECT_NEAR(beta[1], 7.0 / 5.0, 1e-15);
  EXPECT_NEAR(beta[2], 3.0, 1e-14);
  const auto r = Lemma4Chain::weights(3, -2.0 / 7.0);
  EXPECT_NEAR(r[1], 5.0 / 7.0, 1e-15);
  EXPECT_NEAR(r[2], 3.0 / 7.0, 1e-15);
}

TEST(Lemma4Chain, BetaRelationIsOneAtLinearLimit) {
  for (double b : Lemma4Chain::beta_from_relation(5, 0.0)) EXPECT_DOUBLE_EQ(b, 1.0);
}

// At k = 0, beta = 1: v_i = -l_i (z_i - v_{i-1}), so u = -sum_i c_i z_i with
// c_i = prod_{j >= i} l_j, the characteristic polynomial s^n + c_n s^{n-1} + ... + c_1.
std::vector<double> linear_coefficients(const std::vector<double>& l) {
  std::vector<double> c(l.size());
  double prod = 1.0;
  for (std::size_t i = l.size(); i-- > 0;) {
    prod *= l[i];
    c[i] = prod;
  }
  return c;
}

TEST(Lemma4Chain, LinearLimitIsTheClosedFormLinearLaw) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> gain(0.2, 3.0), state(-5.0, 5.0);
  for (std::size_t n = 1; n <= 5; ++n) {
    std::vector<double> l(n);
    for (auto& x : l) x = gain(rng);
    const Lemma4Chain chain(0.0, l, std::vector<double>(n, 1.0));
    const auto c = linear_coefficients(l);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> z(n);
      double expected = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        z[i] = state(rng);
        expected -= c[i] * z[i];
      }
      EXPECT_NEAR(chain.control(z), expected, 1e-12 * (1.0 + std::fabs(expected)));
    }
  }
}

TEST(Lemma4Chain, LinearLimitTrajectoryMatchesMatrixExponential) {
  const std::vector<double> l = {1.0, 2.0, 3.0};
  const Lemma4Chain chain(0.0, l, {1.0, 1.0, 1.0});
  const auto c = linear_coefficients(l);
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  a(0, 1) = a(1, 2) = 1.0;
  for (int i = 0; i < 3; ++i) a(2, i) = -c[i];
  const Eigen::Vector3d z0(1.0, -0.5, 0.25);
  const double horizon = 3.0;
  const Eigen::Vector3d exact = (a * horizon).exp() * z0;
  // RK4 is fourth order: halving the step divides the global error by 2^4 = 16 (asymptotically;
  // [12, 20] allows for the next term at these steps). Steps large enough that the error,
  // not rounding (1e-15), is measured.
  std::vector<double> errors;
  for (double h : {4e-2, 2e-2, 1e-2}) {
    sim::ChainRunOptions o;
    o.step = h;
    o.horizon = horizon;
    const auto run = sim::simulate_chain(chain, std::vector<double>{z0[0], z0[1], z0[2]}, o);
    double e = 0.0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::fabs(run.z_end[i] - exact[i]));
    errors.push_back(e);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    EXPECT_GT(errors[i - 1] / errors[i], 12.0) << "halving " << i;
    EXPECT_LT(errors[i - 1] / errors[i], 20.0) << "halving " << i;
  }
  EXPECT_GT(errors.back(), 1e-12);  // still above rounding, so the ratios measured the method
}

TEST(Lemma4Chain, FastControlEqualsTheStagewiseLaw) {
  // control() folds sig(v)^beta into one power; virtual_controls() evaluates (8) stage by stage.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> state(-4.0, 4.0), gain(-2.0, 3.0);
  for (std::size_t n = 1; n <= 4; ++n) {
    const double k = -0.2;
    std::vector<double> l(n);
    for (auto& x : l) x = gain(rng);
    const Lemma4Chain chain(k, l, Lemma4Chain::beta_from_relation(n, k));
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<double> z(n), v(n);
      for (auto& x : z) x = state(rng);
      chain.virtual_controls(z, v);
      EXPECT_NEAR(chain.control(z), v[n - 1], 1e-12 * (1.0 + std::fabs(v[n - 1])));
    }
  }
}

TEST(Lemma4Chain, LawIsHomogeneousOfDegreeK) {
  // u(Delta_lambda z) = lambda^{r_n + k} u(z), Delta_lambda z_i = lambda^{r_i} z_i, for any
  // positive beta (docs/model.md section 4).
  const double k = -2.0 / 7.0;
  const Lemma4Chain chain(k, {1.0, 1.5, 2.0}, {0.9, 1.3, 2.1});
  const auto r = chain.r();
  const std::vector<double> z = {0.7, -1.2, 0.4};
  for (double lambda : {0.1, 0.5, 2.0, 10.0}) {
    std::vector<double> zl(3);
    for (int i = 0; i < 3; ++i) zl[i] = std::pow(lambda, r[i]) * z[i];
    const double expected = std::pow(lambda, r[2] + k) * chain.control(z);
    EXPECT_NEAR(chain.control(zl), expected, 1e-12 * std::fabs(expected));
  }
}

TEST(Lemma4Chain, SettlingTimeScalesAsLambdaToMinusK) {
  // z_lambda(t) = Delta_lambda z(lambda^k t): with the band on the homogeneous norm scaled by
  // lambda too, T(lambda) = lambda^{-k} T(1) exactly in continuous time.
  const double k = -2.0 / 7.0;
  for (const auto& l : {std::vector<double>{1.0, 1.0}, std::vector<double>{1.0, 2.0, 3.0}}) {
    const std::size_t n = l.size();
    const Lemma4Chain chain(k, l, Lemma4Chain::beta_from_relation(n, k));
    std::vector<double> z0(n, 0.0);
    z0[0] = 1.0;
    auto settle = [&](double lambda, double h) {
      sim::ChainRunOptions o;
      o.step = h;
      o.horizon = 80.0 * std::pow(lambda, -k);
      o.homogeneous_norm = true;
      o.tolerance = 1e-2 * lambda;
      std::vector<double> z(n);
      for (std::size_t i = 0; i < n; ++i) z[i] = std::pow(lambda, chain.r()[i]) * z0[i];
      const auto run = sim::simulate_chain(chain, z, o);
      EXPECT_TRUE(run.settling_time.has_value());
      return run.settling_time.value_or(NAN);
    };
    const double h = 2e-3;
    const double t1 = settle(1.0, h);
    // Discretisation tolerance, derived: the run at lambda is the unit run with step
    // h lambda^k; its error is bounded by the step-halving difference at both steps, x4 margin.
    for (double lambda : {0.25, 4.0}) {
      const double hl = h * std::pow(lambda, k);
      const double e = std::fabs(t1 - settle(1.0, h / 2)) + std::fabs(t1 - settle(1.0, hl)) + 1e-9;
      const double tl = settle(lambda, h);
      EXPECT_NEAR(tl, std::pow(lambda, -k) * t1, 4.0 * e * std::pow(lambda, -k))
          << "n = " << n << ", lambda = " << lambda;
    }
  }
}

TEST(Lemma4Chain, DoubleIntegratorNeverBeatsBangBangBound) {
  // From (a, 0) with |u| <= U, reaching |z1| <= tol with |z2| <= tol takes at least
  // 2 sqrt((a - tol) / U) - tol / U (accelerate then brake; the derivation is in docs/testing.md).
  for (double k : {-0.1, -2.0 / 7.0, -0.45}) {
    for (const auto& l : {std::vector<double>{1.0, 1.0}, std::vector<double>{3.0, 0.5}}) {
      const Lemma4Chain chain(k, l, Lemma4Chain::beta_from_relation(2, k));
      for (double a : {0.5, 2.0, 8.0}) {
        sim::ChainRunOptions o;
        o.step = 1e-3;
        o.horizon = 200.0;
        o.tolerance = 1e-3;
        const auto run = sim::simulate_chain(chain, std::vector<double>{a, 0.0}, o);
        ASSERT_TRUE(run.settling_time.has_value());
        const double u = run.peak_abs_u;
        const double bound = 2.0 * std::sqrt((a - o.tolerance) / u) - o.tolerance / u;
        EXPECT_GE(*run.settling_time, bound) << "k = " << k << ", a = " << a;
      }
    }
  }
}

TEST(Lemma4Chain, RejectsUndefinedExponents) {
  EXPECT_THROW(Lemma4Chain(0.1, {1.0, 1.0}, {1.0, 1.0}), chaintune::InputError);
  EXPECT_THROW(Lemma4Chain(-0.6, {1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}), chaintune::InputError);
  EXPECT_THROW(Lemma4Chain(-0.2, {1.0, 1.0}, {1.0, -1.0}), chaintune::InputError);
  EXPECT_THROW(Lemma4Chain(-0.2, {1.0, 1.0}, {1.0}), chaintune::InputError);
}

TEST(ChainRunOptions, DefaultsAreValidAndAZeroStepIsRefused) {
  EXPECT_NO_THROW(sim::ChainRunOptions{}.validate());
  const Lemma4Chain chain(-0.2, {1.0, 1.0}, Lemma4Chain::beta_from_relation(2, -0.2));
  sim::ChainRunOptions o;
  o.step = 0.0;  // horizon / step = inf steps
  try {
    (void)sim::simulate_chain(chain, std::vector<double>{1.0, 0.0}, o);
    FAIL();
  } catch (const chaintune::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("chain.step"), std::string::npos) << e.what();
  }
  o = sim::ChainRunOptions{};
  o.step = 1e-12;  // 5e13 steps
  EXPECT_THROW((void)sim::simulate_chain(chain, std::vector<double>{1.0, 0.0}, o), chaintune::InputError);
}

}  // namespace
}  // namespace chaintune::control
