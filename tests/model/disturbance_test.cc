// Disturbances honour their stated bounds sup|d|, sup|d'| on dense sampling, and rate() is the
// derivative of value().

#include "chaintune/model/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace chaintune::model {
namespace {

std::vector<Disturbance> all_kinds() {
  SlopeLimitedDisturbance sl;
  sl.rate = 0.5;
  sl.bound = 0.3;
  sl.initial = -0.1;
  sl.switch_times = {0.4, 2.5, 2.7, 6.0, 9.0};
  return {Disturbance(NoDisturbance{}),
          Disturbance(ConstantDisturbance{-0.4}),
          Disturbance(SineDisturbance{0.05, 0.2, 3.0, 0.5}),
          Disturbance(MultisineDisturbance{0.1, {0.1, -0.2, 0.05}, {1.0, 2.5, 7.0}, {0.0, 1.0, 2.0}}),
          Disturbance(sl),
          Disturbance(NoiseDisturbance{0.25, 8.0, 24, 42})};
}

TEST(Disturbance, HonoursStatedBoundsOnDenseSampling) {
  for (const Disturbance& d : all_kinds()) {
    double max_abs = 0.0, max_rate = 0.0;
    for (int i = 0; i <= 200000; ++i) {
      const double t = i * 1e-4;
      max_abs = std::max(max_abs, std::fabs(d.value(t)));
      max_rate = std::max(max_rate, std::fabs(d.rate(t)));
    }
    EXPECT_LE(max_abs, d.sup_abs() + 1e-12) << d.type_name();
    EXPECT_LE(max_rate, d.sup_rate() + 1e-12) << d.type_name();
  }
}

TEST(Disturbance, RateIsTheDerivativeOfValue) {
  const double h = 1e-6;
  for (const Disturbance& d : all_kinds()) {
    for (double t = 0.013; t < 20.0; t += 0.37) {
      // Central difference: error h^2/6 sup|d'''| < 1e-9 for these signals; kinks of the
      // slope-limited signal are avoided by comparing one-sided there.
      const double fd = (d.value(t + h) - d.value(t - h)) / (2 * h);
      const double one_sided = (d.value(t + h) - d.value(t)) / h;
      EXPECT_TRUE(std::fabs(fd - d.rate(t)) < 1e-6 || std::fabs(one_sided - d.rate(t)) < 1e-6)
          << d.type_name() << " t = " << t;
    }
  }
}

TEST(Disturbance, SlopeLimitedIsTheExtremalSignal) {
  SlopeLimitedDisturbance s;
  s.rate = 1.0;
  s.bound = 0.5;
  s.initial = 0.0;
  s.switch_times = {2.0};
  const Disturbance d(s);
  EXPECT_NEAR(d.value(0.25), 0.25, 1e-15);  // rising at rate 1
  EXPECT_NEAR(d.value(1.0), 0.5, 1e-15);    // clipped at the bound from t = 0.5
  EXPECT_EQ(d.rate(1.0), 0.0);
  EXPECT_NEAR(d.value(2.5), 0.0, 1e-15);    // falling from t = 2 at rate 1
  EXPECT_NEAR(d.value(4.0), -0.5, 1e-15);   // clipped below
  EXPECT_EQ(d.sup_abs(), 0.5);
  EXPECT_EQ(d.sup_rate(), 1.0);
}

TEST(Disturbance, NoiseIsReproducibleFromItsSeed) {
  const Disturbance a(NoiseDisturbance{0.2, 5.0, 16, 7}), b(NoiseDisturbance{0.2, 5.0, 16, 7});
  const Disturbance c(NoiseDisturbance{0.2, 5.0, 16, 8});
  double diff = 0.0;
  for (double t = 0; t < 10; t += 0.1) {
    EXPECT_EQ(a.value(t), b.value(t));
    diff = std::max(diff, std::fabs(a.value(t) - c.value(t)));
  }
  EXPECT_GT(diff, 1e-3);
}

}  // namespace
}  // namespace chaintune::model
