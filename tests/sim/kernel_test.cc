// The kernel's RK4 step is odeint's runge_kutta4_classic, bit for bit: the scalar path switched
// from odeint to the kernel (which the lanes share) without changing a result.

#include <gtest/gtest.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "chaintune/kernel/kernel.h"

namespace chaintune::kernel {
namespace {

using State = std::array<double, 5>;

// The plant (1) with torques and disturbances that depend on x and t, so that every stage of
// the step sees different values.
struct Rhs {
  void operator()(const State& x, State& dx, double t) const {
    plant_rhs(x, dx, std::sin(3.0 * t) - 0.7 * x[0], std::cos(t) * x[1], 0.1 * std::sin(2.0 * t),
              0.3 * std::sin(t + x[4]));
  }
};

TEST(Kernel, Rk4StepIsOdeintsClassicalRungeKuttaBitForBit) {
  State a = {2.5, 1.0, -0.4, 6.0, 0.3};
  State b = a;
  boost::numeric::odeint::runge_kutta4_classic<State> stepper;
  const Rhs rhs;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-3, h = 1e-3;
    stepper.do_step(rhs, a, t, h);
    rk4_step(rhs, b, t, h);
  }
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a[i], b[i]) << "component " << i;
    EXPECT_TRUE(std::isfinite(b[i]));
  }
}

TEST(Kernel, Rk4IsFourthOrder) {
  // x' = x on [0, 1]: the error at t = 1 falls 16-fold when the step halves.
  auto error = [](int n) {
    std::array<double, 1> x = {1.0};
    const auto rhs = [](const std::array<double, 1>& y, std::array<double, 1>& dy, double) { dy[0] = y[0]; };
    for (int k = 0; k < n; ++k) rk4_step(rhs, x, k / static_cast<double>(n), 1.0 / n);
    return std::fabs(x[0] - std::exp(1.0));
  };
  EXPECT_NEAR(error(20) / error(40), 16.0, 0.5);
}

}  // namespace
}  // namespace chaintune::kernel
