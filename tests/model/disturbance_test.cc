// Disturbances honour their stated bounds sup|d|, sup|d'| on dense sampling, and rate() is the
// derivative of value().

#include "chaintune/model/disturbance.h"
#include "chaintune/model/fields.h"
#include "chaintune/model/target.h"

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/core/error.h"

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

TEST(Disturbance, NoiseOnTheTwoChannelsIsIndependentOnTheSameSeed) {
  NoiseDisturbance n1, n2;
  n2.channel = 2;
  const Disturbance d1(n1), d2(n2);
  double diff = 0.0, dot = 0.0, e1 = 0.0, e2 = 0.0;
  for (double t = 0; t < 200; t += 0.05) {
    diff = std::max(diff, std::fabs(d1.value(t) - d2.value(t)));
    dot += d1.value(t) * d2.value(t);
    e1 += d1.value(t) * d1.value(t);
    e2 += d2.value(t) * d2.value(t);
  }
  EXPECT_GT(diff, 1e-2);
  // Independent random phases: the sample correlation over 200 s (about 160 correlation times
  // at 5 rad/s bandwidth) has a standard deviation near 0.08; identical signals would give 1.
  EXPECT_LT(std::fabs(dot) / std::sqrt(e1 * e2), 0.4);
}

TEST(Disturbance, TheStatedBoundsOfOneSineAreTight) {
  // For one sinusoid the triangle-inequality bounds |offset| + |A| and |A w| are attained, so
  // dense sampling must come within 0.1% of them (the sampling step is 1e-4 of the period).
  const Disturbance d(SineDisturbance{0.05, 0.2, 3.0, 0.5});
  double max_abs = 0.0, max_rate = 0.0;
  const double step = 2.0 * 3.14159265358979 / 3.0 * 1e-4;
  for (int i = 0; i <= 20000; ++i) {
    max_abs = std::max(max_abs, std::fabs(d.value(i * step)));
    max_rate = std::max(max_rate, std::fabs(d.rate(i * step)));
  }
  EXPECT_GE(max_abs, 0.999 * d.sup_abs());
  EXPECT_GE(max_rate, 0.999 * d.sup_rate());
  EXPECT_DOUBLE_EQ(d.sup_abs(), 0.25);
  EXPECT_DOUBLE_EQ(d.sup_rate(), 0.6);
}

// The message of the InputError a constructor throws.
template <typename Spec>
std::string refusal(const Spec& spec) {
  try {
    (void)Disturbance(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Disturbance, ConstructorsRefuseInconsistentSpecsAndNameTheField) {
  EXPECT_EQ(refusal(MultisineDisturbance{0.0, {0.1, 0.2}, {1.0}, {0.0, 0.0}}),
            "<study>: multisine.omega: expected 2 entries (one per amplitude), got 1 entries");
  EXPECT_NE(refusal(MultisineDisturbance{0.0, {0.1}, {1.0}, {}}).find("multisine.phase"),
            std::string::npos);
  EXPECT_NE(refusal(MultisineDisturbance{0.0, {0.1}, {-1.0}, {0.0}}).find("multisine.omega"),
            std::string::npos);
  SlopeLimitedDisturbance sl;
  sl.switch_times = {2.0, 1.0};
  EXPECT_NE(refusal(sl).find("slope_limited.switch_times"), std::string::npos);
  sl = {};
  sl.initial = 2.0;  // beyond the bound 1
  EXPECT_NE(refusal(sl).find("slope_limited.initial"), std::string::npos);
  sl = {};
  sl.rate = 0.0;
  EXPECT_NE(refusal(sl).find("slope_limited.rate"), std::string::npos);
  sl = {};
  sl.initial_direction = 0;
  EXPECT_NE(refusal(sl).find("slope_limited.initial_direction"), std::string::npos);
  NoiseDisturbance n;
  n.components = 0;
  EXPECT_NE(refusal(n).find("noise.components"), std::string::npos);
  n = {};
  n.channel = 3;
  EXPECT_NE(refusal(n).find("noise.channel"), std::string::npos);
  EXPECT_NE(refusal(SineDisturbance{NAN, 0.1, 1.0, 0.0}).find("sine.offset"), std::string::npos);
  EXPECT_NE(refusal(ConstantDisturbance{INFINITY}).find("constant.value"), std::string::npos);
  EXPECT_EQ(refusal(SineDisturbance{0.0, 0.1, 1.0, 0.0}), "");
}

}  // namespace
}  // namespace chaintune::model

namespace chaintune::model {
namespace {

// Every number of a type's field list set just outside its domain (below lo, or NaN where the
// domain is all finite numbers): the constructor refuses it with the list's own words, the
// words the loader uses, so a domain is stated once.
template <typename Spec, typename Make>
void refuses_outside_its_list(const Spec& valid, std::string_view type, Make make) {
  int checked = 0;
  for (const auto& f : fields(valid)) {
    if (f.kind != FieldSpec::Kind::kNumber && f.kind != FieldSpec::Kind::kNumbers) continue;
    SCOPED_TRACE(std::string(type) + "." + std::string(f.key));
    const double bad = std::isfinite(f.lo) ? f.lo - 1.0 : NAN;
    Spec s = valid;
    FieldValue v = f.get(s);
    if (v.x.empty()) v.x = {bad};
    for (double& x : v.x) x = bad;
    f.set(s, v);
    ++checked;
    try {
      make(s);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      const std::string words = f.kind == FieldSpec::Kind::kNumber ? f.expected_number() : f.expected_numbers(f.size);
      EXPECT_NE(std::string(e.what()).find(std::string(type) + "." + std::string(f.key) + ": expected " + words),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_GT(checked, 0) << type;
}

TEST(Disturbance, TheConstructorsRefuseWhatTheFieldListsRefuseInTheirWords) {
  const auto make = [](const auto& s) { (void)Disturbance(s); };
  refuses_outside_its_list(ConstantDisturbance{0.1}, "constant", make);
  refuses_outside_its_list(SineDisturbance{0.0, 0.1, 1.0, 0.0}, "sine", make);
  SlopeLimitedDisturbance sl;
  sl.rate = 0.2;
  sl.bound = 0.1;
  refuses_outside_its_list(sl, "slope_limited", make);
  NoiseDisturbance n;
  n.bound = 0.1;
  n.bandwidth = 5.0;
  refuses_outside_its_list(n, "noise", make);
}

TEST(Target, TheConstructorsRefuseWhatTheFieldListsRefuseInTheirWords) {
  const auto make = [](const auto& s) { (void)Target(s); };
  refuses_outside_its_list(ConstantVelocityTarget{}, "constant_velocity", make);
  SinusoidTarget sin;
  sin.c = {1.0, 0.0};
  refuses_outside_its_list(sin, "sinusoid", make);
  LaneChangeTarget lc;
  refuses_outside_its_list(lc, "lane_change", make);
}

}  // namespace
}  // namespace chaintune::model
