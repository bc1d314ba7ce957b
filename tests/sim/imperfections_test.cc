// The implementation's imperfections, each against what it must do: an input gain scales the
// torque the plant receives, measurement noise stays within its amplitude, jitter moves the
// sampling instants within its fraction of the period, and a delay hands the controller the
// measurement of D periods ago.

#include <gtest/gtest.h>

#include <cmath>

#include "chaintune/core/error.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::sim {
namespace {

// tau = (c1, c2) constant; records what it was given at each sample.
class RecordingLaw final : public control::Controller {
 public:
  explicit RecordingLaw(std::vector<control::ControlInput>* seen, double c1 = 0.0) : seen_(seen), c1_(c1) {}
  [[nodiscard]] std::unique_ptr<Controller> clone() const override {
    return std::make_unique<RecordingLaw>(*this);
  }
  control::ControlOutput sample(const control::ControlInput& in) override {
    if (seen_ != nullptr) seen_->push_back(in);
    control::ControlOutput out;
    out.tau1 = c1_;
    return out;
  }
  [[nodiscard]] std::size_t continuous_states() const override { return 0; }
  control::ControlOutput continuous(const control::ControlInput&, std::span<const double>,
                                    std::span<double>) const override {
    return {};
  }

 private:
  std::vector<control::ControlInput>* seen_;
  double c1_;
};

Study quiet_study() {
  Study s;
  s.target = model::Target(model::ConstantVelocityTarget{{0.0, 0.0}, {1.0, 0.0}});
  s.initial = {0.0, 0.0, 0.0, 0.0, 0.0};
  s.simulation.horizon = 2.0;
  s.simulation.log_decimation = 1;
  return s;
}

TEST(Imperfections, InputGainScalesTheTorqueThePlantReceives) {
  // u1' = g tau1 with tau1 = 0.5 held: ut1(T) = g 0.5 T exactly (RK4 integrates a constant).
  Study s = quiet_study();
  s.imperfections.input_gain = {0.8, 1.0};
  TrajectoryLog log;
  (void)simulate(s, RecordingLaw(nullptr, 0.5), &log);
  EXPECT_NEAR(log.rows.back().z.ut1, 0.8 * 0.5 * 2.0, 1e-12);
  EXPECT_EQ(log.rows.back().tau1, 0.5);  // the commanded torque is unchanged
}

TEST(Imperfections, MeasurementNoiseStaysWithinItsAmplitudeAndIsFresh) {
  Study s = quiet_study();
  s.imperfections.noise = {0.01, 0.02, 0.0, 0.03, 0.0};
  std::vector<control::ControlInput> seen;
  TrajectoryLog log;
  (void)simulate(s, RecordingLaw(&seen), &log);
  ASSERT_EQ(seen.size(), 2000u);
  std::array<double, 5> max{}, mean{};
  for (std::size_t k = 0; k < seen.size(); ++k)
    for (std::size_t j = 0; j < 5; ++j) {
      const double n = seen[k].x.v[j] - log.rows[k].x.v[j];  // measured - true
      max[j] = std::max(max[j], std::fabs(n));
      mean[j] += n / static_cast<double>(seen.size());
    }
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_LE(max[j], s.imperfections.noise[j]) << j;
    // Uniform on [-a, a]: 2000 draws come within 1% of the edge with probability 1 - 0.99^2000,
    // and their mean has standard deviation a / sqrt(3 * 2000) = 0.013 a.
    if (s.imperfections.noise[j] > 0.0) {
      EXPECT_GT(max[j], 0.99 * s.imperfections.noise[j]) << j;
      EXPECT_LT(std::fabs(mean[j]), 0.06 * s.imperfections.noise[j]) << j;
    } else {
      EXPECT_EQ(max[j], 0.0) << j;
    }
  }
  // The error coordinates the controller sees are those of the measured state.
  EXPECT_NE(seen[5].z.e1, log.rows[5].z.e1);
}

TEST(Imperfections, JitterMovesTheSamplingInstantsWithinItsFraction) {
  Study s = quiet_study();
  s.imperfections.jitter = 0.2;
  std::vector<control::ControlInput> seen;
  (void)simulate(s, RecordingLaw(&seen), nullptr);
  const double theta = s.simulation.control_period;
  EXPECT_EQ(seen.front().t, 0.0);
  double largest = 0.0;
  for (std::size_t k = 1; k < seen.size(); ++k) {
    const double j = (seen[k].t - static_cast<double>(k) * theta) / theta;
    EXPECT_LE(std::fabs(j), 0.2 + 1e-9) << k;
    largest = std::max(largest, std::fabs(j));
    EXPECT_GT(seen[k].t, seen[k - 1].t);
  }
  EXPECT_GT(largest, 0.19);
}

TEST(Imperfections, ADelayHandsTheControllerAnOldMeasurement) {
  Study s = quiet_study();
  s.imperfections.delay_periods = 3;
  std::vector<control::ControlInput> seen;
  (void)simulate(s, RecordingLaw(&seen), nullptr);
  const double theta = s.simulation.control_period;
  for (std::size_t k = 0; k < seen.size(); ++k)
    EXPECT_NEAR(seen[k].t, std::max(0.0, static_cast<double>(k) - 3.0) * theta, 1e-12) << k;
}

TEST(Imperfections, OffByDefaultAndRefusedWhereTheyMeanNothing) {
  EXPECT_FALSE(Imperfections{}.active());
  Study s;
  s.imperfections.jitter = 0.6;
  EXPECT_THROW(validate(s), InputError);
  s = Study{};
  s.imperfections.noise[2] = 0.1;
  s.simulation.mode = Mode::kContinuous;
  EXPECT_THROW(validate(s), InputError);
  s = Study{};
  s.imperfections.input_gain = {0.0, 1.0};
  EXPECT_THROW(validate(s), InputError);
}

TEST(Imperfections, TheSameSeedGivesTheSameRunAndAnotherSeedAnother) {
  Study s;
  s.imperfections.noise = {0.01, 0.01, 0.01, 0.01, 0.01};
  s.imperfections.jitter = 0.1;
  s.simulation.horizon = 5.0;
  const RunSummary a = simulate(s), b = simulate(s);
  EXPECT_EQ(a.sub[1].itae, b.sub[1].itae);
  s.imperfections.seed = 2;
  EXPECT_NE(simulate(s).sub[1].itae, a.sub[1].itae);
}

}  // namespace
}  // namespace chaintune::sim
