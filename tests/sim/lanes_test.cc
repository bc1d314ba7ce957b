// The lanes engine against the scalar path: with the C library's pow, sin and cos in the lanes
// the two must be bit-identical (the lane logic: packing, masks, endings); with Highway's vector
// maths, within what the loop's own sensitivity allows (same status, settling within 1e-3 s,
// peaks and ITAE within 1e-6 relative).

#include <gtest/gtest.h>

#include <Random123/philox.h>
#include <Random123/uniform.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "chaintune/core/error.h"
#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"
#include "sim/lanes_test_studies.h"

namespace chaintune::sim {
namespace {

// Every number of two summaries, bit for bit (NaN-free fields; optionals compared by value).
void expect_identical(const RunSummary& a, const RunSummary& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.settled, b.settled);
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.diverged_at, b.diverged_at);
  EXPECT_EQ(a.gave_up, b.gave_up);
  EXPECT_EQ(a.stopped, b.stopped);
  EXPECT_EQ(a.overall_settling_time, b.overall_settling_time);
  EXPECT_EQ(a.t_end, b.t_end);
  EXPECT_EQ(a.samples, b.samples);
  for (std::size_t i = 0; i < 2; ++i) {
    const SubsystemMetrics& x = a.sub[i];
    const SubsystemMetrics& y = b.sub[i];
    EXPECT_EQ(x.settling_time, y.settling_time);
    EXPECT_EQ(x.itae, y.itae);
    EXPECT_EQ(x.residual_band, y.residual_band);
    EXPECT_EQ(x.peak_torque, y.peak_torque);
    EXPECT_EQ(x.energy, y.energy);
    EXPECT_EQ(x.torque_variation, y.torque_variation);
    EXPECT_EQ(x.reaching_time, y.reaching_time);
    EXPECT_EQ(x.eps0, y.eps0);
    EXPECT_EQ(x.sliding_band, y.sliding_band);
    EXPECT_EQ(x.max_abs_tau_r, y.max_abs_tau_r);
    EXPECT_EQ(x.reaching_margin, y.reaching_margin);
    EXPECT_EQ(x.saturated_fraction, y.saturated_fraction);
  }
}

void expect_close(const RunSummary& lanes, const RunSummary& scalar, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_STREQ(status(lanes), status(scalar));
  EXPECT_LE(departure(lanes, scalar), 1.0);
}

// The run on the scalar path (simulate() would take the lanes for a run they can take).
RunSummary scalar_run(Study s, const RunControl& control = {}) {
  s.simulation.engine = Engine::kScalar;
  return simulate(s, control);
}

std::vector<RunSummary> scalar_runs(const std::vector<Study>& studies) {
  std::vector<RunSummary> out;
  for (const Study& s : studies) out.push_back(scalar_run(s));
  return out;
}

BatchOptions scalar_maths() {
  BatchOptions o;
  o.lane_maths = LaneMaths::kScalar;
  return o;
}

TEST(Lanes, DispatchPicksATargetAndReportsIt) {
  const LanesTarget t = lanes_target();
  EXPECT_FALSE(t.name.empty());
  EXPECT_GE(t.lanes, 1u);
  const std::vector<std::string> available = available_lanes_targets();
  ASSERT_FALSE(available.empty());
  EXPECT_EQ(available.front(), t.name) << "dispatch picks the best target the CPU has";
  EXPECT_FALSE(restrict_lanes_target("NO_SUCH_TARGET"));
  EXPECT_EQ(lanes_target().name, t.name);
}

TEST(Lanes, SigIsExactAtZeroOddAndOneForAOfOne) {
  const std::vector<double> x = {0.0, -0.0, 1e-300, -1e-300, 0.37, -0.37, 5.0, -5.0, 1e5, -1e5, 2.5, -2.5};
  const std::vector<double> a = {0.7, 0.7, 0.71428, 0.71428, 0.71428, 0.71428, 1.4, 1.4, 0.6, 0.6, 1.0, 1.0};
  for (const LaneMaths maths : {LaneMaths::kVector, LaneMaths::kScalar}) {
    std::vector<double> out(x.size());
    lanes_sig(x, a, out, maths);
    EXPECT_EQ(out[0], 0.0);
    EXPECT_FALSE(std::signbit(out[0]));
    EXPECT_EQ(out[1], 0.0);
    EXPECT_TRUE(std::signbit(out[1])) << "sig(-0) = -0, as copysign(pow(0, a), -0)";
    for (std::size_t i = 2; i < x.size(); i += 2)
      EXPECT_EQ(out[i + 1], -out[i]) << "odd at x = " << x[i];  // bit for bit
    EXPECT_EQ(out[10], 2.5);
    EXPECT_EQ(out[11], -2.5);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double ref = sig(x[i], a[i]);
      if (maths == LaneMaths::kScalar) {
        EXPECT_EQ(out[i], ref) << "x = " << x[i];
      } else {
        EXPECT_LE(std::fabs(out[i] - ref), 3.0 * 2.3e-16 * std::fabs(ref)) << "x = " << x[i];  // pow-inl.h: 2 ulp
      }
    }
  }
}

TEST(Lanes, ScalarMathsMakeTheLanesBitIdenticalWithTheScalarPath) {
  const std::vector<Study> studies = random_studies(30);
  const std::vector<RunSummary> scalar = scalar_runs(studies);
  const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
  ASSERT_EQ(lanes.size(), studies.size());
  for (std::size_t i = 0; i < studies.size(); ++i) {
    EXPECT_TRUE(lanes[i].lanes) << i;
    EXPECT_FALSE(scalar[i].lanes) << i;
    expect_identical(lanes[i], scalar[i], "study " + std::to_string(i));
  }
}

// Restricts dispatch to one target for a scope, and restores every target however it ends.
struct TargetRestriction {
  explicit TargetRestriction(const std::string& target) : ok(restrict_lanes_target(target)) {}
  ~TargetRestriction() { restrict_lanes_target(""); }
  TargetRestriction(const TargetRestriction&) = delete;
  TargetRestriction& operator=(const TargetRestriction&) = delete;
  bool ok;
};

TEST(Lanes, EveryImperfectionRunsInTheLanesBitIdenticalWithTheScalarPathOnEveryTarget) {
  // Noise on some channels, jitter, delays of 0 to 2 periods and input gains, different in each
  // lane of a group (each lane its own seed, so its own draws and instants).
  std::vector<Study> studies;
  for (std::uint64_t i = 0; i < 30; ++i) studies.push_back(with_imperfections(random_study(i, static_cast<int>(i)), i));
  ASSERT_TRUE(plan_batch(studies).scalar.empty()) << "the lanes take every imperfection";
  const std::vector<RunSummary> scalar = scalar_runs(studies);
  for (const std::string& target : available_lanes_targets()) {
    const TargetRestriction only(target);
    ASSERT_TRUE(only.ok) << target;
    const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
    for (std::size_t i = 0; i < studies.size(); ++i) {
      EXPECT_TRUE(lanes[i].lanes);
      expect_identical(lanes[i], scalar[i], target + ", study " + std::to_string(i));
    }
  }
  // The imperfections act: without noise, jitter and delay every such run's ITAE is another.
  for (std::size_t i = 0; i < studies.size(); ++i) {
    const Imperfections& imp = studies[i].imperfections;
    if (imp.jitter == 0.0 && imp.delay_periods == 0 && imp.noise == std::array<double, 5>{}) continue;
    Study clean = studies[i];
    clean.imperfections = Imperfections{};
    clean.imperfections.input_gain = studies[i].imperfections.input_gain;
    EXPECT_NE(scalar_run(clean).sub[0].itae, scalar[i].sub[0].itae) << i;
  }
}

// The distance of `got` from the exact `want` in units in the last place of the double nearest
// `want` (x87 long double's 64-bit significand is the reference: 11 more bits than double).
double ulps(double got, long double want) {
  const auto nearest = static_cast<double>(want);
  const double ulp = std::nextafter(std::fabs(nearest), std::numeric_limits<double>::infinity()) - std::fabs(nearest);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - want) / ulp);
}

TEST(Lanes, ThePowerIsWithinTwoUlpOfTheExactOneOnEveryTarget) {
  // pow-inl.h's bound (docs/simulation.md, "The lanes' pow"): 2 ulp against long double's powl,
  // on a million pairs spread over the bases and exponents the law meets (|x| from 1e-300 to
  // 1e300 log-uniformly, and near 1; a from 0.05 to 4, with the exponents of (11) for
  // p/q = 5/7 exactly), and the edges: zero, subnormals, infinity, NaN, results that
  // overflow or fall subnormal (these through std::pow's own path, exact as std::pow).
  r123::Philox4x64 rng;
  std::vector<double> x, a;
  const std::vector<double> law = {0.7142857142857143, 1.4, 0.4285714285714286, 1.2857142857142856,
                                   2.9999999999999996, 0.11111111111111116};
  for (std::uint64_t i = 0; i < 1000000; ++i) {
    const auto r = rng({{i, 0, 0, 0}}, {{7, 0}});
    const double u0 = r123::u01<double>(r[0]), u1 = r123::u01<double>(r[1]);
    double xi = i % 4 == 0 ? 1.0 + (u0 - 0.5) * 1e-3 : std::exp((u0 - 0.5) * 2.0 * 690.0);
    const double ai = i % 3 == 0 ? law[i % law.size()] : 0.05 + 3.95 * u1;
    if (std::fabs(ai * std::log(xi)) > 700.0) xi = std::exp((u0 - 0.5) * 2.0 * 700.0 / ai);
    x.push_back(xi);
    a.push_back(ai);
  }
  const std::vector<double> edge_x = {0.0, 4.9e-324, 1e-310, 2.2250738585072014e-308, 1e-300, 1e300,
                                      1.7976931348623157e308, std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::quiet_NaN(), 1e-200, 1e200, 1.0};
  const std::vector<double> edge_a = {0.7, 0.7, 0.5, 1.3, 3.5, 2.5, 0.9, 0.7, 1.3, 1.6, 3.6, 2.0};
  x.insert(x.end(), edge_x.begin(), edge_x.end());
  a.insert(a.end(), edge_a.begin(), edge_a.end());
  for (const std::string& target : available_lanes_targets()) {
    SCOPED_TRACE(target);
    const TargetRestriction only(target);
    ASSERT_TRUE(only.ok);
    std::vector<double> out(x.size());
    lanes_sig(x, a, out);
    double worst = 0.0;
    std::size_t worst_i = 0;
    for (std::size_t i = 0; i + edge_x.size() < x.size(); ++i) {
      const double e = ulps(out[i], std::pow(static_cast<long double>(x[i]), static_cast<long double>(a[i])));
      if (e > worst) worst = e, worst_i = i;
    }
    EXPECT_LE(worst, 2.0) << "x = " << x[worst_i] << ", a = " << a[worst_i];
    for (std::size_t i = x.size() - edge_x.size(); i < x.size(); ++i) {
      const double want = std::pow(x[i], a[i]);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(out[i])) << "x = " << x[i];
      } else if (std::isnormal(x[i]) && std::isnormal(want)) {
        EXPECT_LE(ulps(out[i], std::pow(static_cast<long double>(x[i]), static_cast<long double>(a[i]))), 2.0)
            << "x = " << x[i];
      } else {
        EXPECT_EQ(out[i], want) << "x = " << x[i] << ", a = " << a[i];  // beyond the fast path: std::pow
      }
    }
  }
}

TEST(Lanes, ThePowerOfOneExponentIsWithinFourUlpOfTheExactOneOnEveryTarget) {
  // pow_table.h's bound (docs/simulation.md, "The lanes' pow"): the law's exponents for p/q = 5/7
  // and random ones in (0, 7], each on 200 000 bases over the fast path's range (2^-128 to
  // 2^127, log-uniformly, and near 1) and the edges beyond it, which take std::pow exactly.
  r123::Philox4x64 rng;
  std::vector<double> exponents = {0.7142857142857143, 1.4, 0.4285714285714286, 1.2857142857142856,
                                   2.9999999999999996, 0.11111111111111116, 7.0};
  for (std::uint64_t i = 0; i < 5; ++i) exponents.push_back(7.0 * r123::u01<double>(rng({{i, 1, 0, 0}}, {{9, 0}})[0]));
  std::vector<double> x;
  for (std::uint64_t i = 0; i < 200000; ++i) {
    const double u = r123::u01<double>(rng({{i, 0, 0, 0}}, {{8, 0}})[0]);
    x.push_back(i % 4 == 0 ? 1.0 + (u - 0.5) * 1e-3 : std::exp2((u - 0.5) * 2.0 * 127.9));
  }
  const std::vector<double> edge = {0.0, 4.9e-324, 1e-310, 2.2250738585072014e-308, 1e-300, 1e300, 1e-39, 1e39,
                                    1.7976931348623157e308, std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::quiet_NaN()};
  x.insert(x.end(), edge.begin(), edge.end());
  for (const std::string& target : available_lanes_targets()) {
    SCOPED_TRACE(target);
    const TargetRestriction only(target);
    ASSERT_TRUE(only.ok);
    for (const double a : exponents) {
      std::vector<double> out(x.size());
      // a in (0, 7]: tables on the targets with vectors and a fused multiply-add; elsewhere
      // std::pow, exact to the tests below.
      const bool tabled = lanes_sig_fixed(x, a, out);
      EXPECT_EQ(tabled, target.rfind("AVX", 0) == 0) << a;
      double worst = 0.0;
      std::size_t worst_i = 0;
      for (std::size_t i = 0; i + edge.size() < x.size(); ++i) {
        const double e = ulps(out[i], std::pow(static_cast<long double>(x[i]), static_cast<long double>(a)));
        if (e > worst) worst = e, worst_i = i;
      }
      EXPECT_LE(worst, 4.0) << "x = " << x[worst_i] << ", a = " << a;
      for (std::size_t i = x.size() - edge.size(); i < x.size(); ++i) {
        const double want = std::pow(x[i], a);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(out[i])) << "x = " << x[i];
        } else if (std::isnormal(x[i]) && std::isnormal(want) && std::fabs(std::log2(x[i])) < 128.0) {
          EXPECT_LE(ulps(out[i], std::pow(static_cast<long double>(x[i]), static_cast<long double>(a))), 4.0) << x[i];
        } else {
          EXPECT_EQ(out[i], want) << "x = " << x[i] << ", a = " << a;  // beyond the fast path: std::pow
        }
      }
    }
  }
  // Beyond (0, 7]: no tables, and the general power's values.
  const std::vector<double> some = {2.0, 1e-20, 3.5};
  for (const double a : {7.5, -1.0, 0.0}) {
    std::vector<double> out(some.size()), general(some.size());
    EXPECT_FALSE(lanes_sig_fixed(some, a, out)) << a;
    lanes_sig(some, std::vector<double>(some.size(), a), general);
    EXPECT_EQ(out, general) << a;
  }
}

TEST(Lanes, ARunsNumbersDoNotDependOnTheExponentsOfItsGroup) {
  // With the vector maths, a lane's powers come from its exponent's tables whether the group
  // shares them (one table, permuted) or not (each lane's, gathered), and the general power
  // where there are none (k = 0: exponent 1; a large beta_2): a run alone, in a group of its
  // own gains, and in a group of mixed degrees gives the same numbers, bit for bit.
  // On every target the CPU has (AVX-512 permutes the shared table and gathers the others).
  const std::vector<double> ks = {-2.0 / 7.0, -0.2, 0.0, -2.0 / 7.0, -0.1, -0.45, -0.3, -2.0 / 7.0};
  for (const std::string& target : available_lanes_targets()) {
    SCOPED_TRACE(target);
    const TargetRestriction only(target);
    ASSERT_TRUE(only.ok);
    std::vector<Study> mixed, same;
    for (std::size_t i = 0; i < std::min(ks.size(), lanes_target().lanes); ++i) {  // one group
      Study s = random_study(40 + i, 0);
      s.simulation.horizon = 4.0;
      same.push_back(s);
      s.gains.set_k(ks[i]);  // -0.45: beta_2 = 14.5, beyond the tables
      mixed.push_back(s);
    }
    for (const std::vector<Study>* group : {&mixed, &same}) {
      std::vector<const Study*> ptrs;
      for (const Study& s : *group) ptrs.push_back(&s);
      std::vector<RunSummary> together(ptrs.size());
      simulate_lane_group(ptrs, together);
      for (std::size_t i = 0; i < ptrs.size(); ++i) {
        std::vector<RunSummary> alone(1);
        simulate_lane_group(std::span<const Study* const>(&ptrs[i], 1), alone);
        expect_identical(together[i], alone[0], (group == &mixed ? "mixed, lane " : "shared, lane ") + std::to_string(i));
      }
    }
    // The vector maths are not the C library's: the runs differ from the scalar path's somewhere
    // (where the target has them).
    if (target.rfind("AVX", 0) != 0) continue;
    bool differs = false;
    for (const Study& s : same) {
      std::vector<const Study*> one = {&s};
      std::vector<RunSummary> out(1);
      simulate_lane_group(one, out);
      differs = differs || out[0].sub[1].itae != scalar_run(s).sub[1].itae;
    }
    EXPECT_TRUE(differs);
  }
}

TEST(Lanes, JitteredLanesKeepTheirOwnInstantsAndLogThem) {
  // One study, eight seeds: one group whose lanes sample at different instants.
  std::vector<Study> studies;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Study s = random_study(7, 0);
    s.imperfections.jitter = 0.2;
    s.imperfections.seed = seed;
    studies.push_back(s);
  }
  const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
  for (std::size_t i = 0; i < studies.size(); ++i) expect_identical(lanes[i], scalar_run(studies[i]), "seed " + std::to_string(i + 1));
  EXPECT_NE(lanes[0].sub[0].itae, lanes[1].sub[0].itae) << "other instants, another run";
  // Lane 0's log holds its own instants: off the grid by at most 20% of the period, on it at 0
  // and T_end, and the same rows as the scalar path's.
  TrajectoryLog in_lanes, scalar;
  RunControl c;
  c.log = &in_lanes;
  std::vector<const Study*> group;
  for (const Study& s : studies) group.push_back(&s);
  std::vector<RunSummary> out(group.size());
  simulate_lane_group(std::span<const Study* const>(group.data(), std::min(group.size(), lanes_target().lanes)),
                      std::span<RunSummary>(out.data(), std::min(group.size(), lanes_target().lanes)), c,
                      LaneMaths::kScalar);
  c.log = &scalar;
  (void)scalar_run(studies[0], c);
  ASSERT_EQ(in_lanes.rows.size(), scalar.rows.size());
  const double theta = studies[0].simulation.control_period;
  bool off_grid = false;
  for (std::size_t r = 0; r < scalar.rows.size(); ++r) {
    EXPECT_EQ(in_lanes.rows[r].t, scalar.rows[r].t);
    EXPECT_EQ(in_lanes.rows[r].tau1, scalar.rows[r].tau1);
    const double k = std::round(scalar.rows[r].t / theta);
    EXPECT_LE(std::fabs(scalar.rows[r].t - k * theta), 0.2 * theta * (1 + 1e-9));
    off_grid = off_grid || std::fabs(scalar.rows[r].t - k * theta) > 1e-3 * theta;
  }
  EXPECT_TRUE(off_grid);
  EXPECT_EQ(scalar.rows.front().t, 0.0);
  EXPECT_EQ(scalar.rows.back().t, studies[0].simulation.horizon);
}

TEST(Lanes, ADelayLongerThanTheRunActsOnTheFirstSampleThroughout) {
  // 200 samples; delays of 300 and 1000 periods both hand the law sample 0 at every sample, so
  // the two runs are one, in the lanes and on the scalar path.
  std::vector<Study> studies(2, random_study(3, 0));
  for (Study& s : studies) s.simulation.horizon = 200 * s.simulation.control_period;
  studies[0].imperfections.delay_periods = 300;
  studies[1].imperfections.delay_periods = 1000;
  const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
  for (std::size_t i = 0; i < 2; ++i) expect_identical(lanes[i], scalar_run(studies[i]), "delay " + std::to_string(i));
  expect_identical(lanes[0], lanes[1], "300 and 1000 periods");
  Study shorter = studies[0];
  shorter.imperfections.delay_periods = 100;  // within the run: another run
  EXPECT_NE(scalar_run(shorter).sub[0].itae, lanes[0].sub[0].itae);
}

TEST(Lanes, EveryTargetTheCpuHasIsBitIdenticalUnderScalarMathsAndCloseUnderItsOwn) {
  std::vector<Study> studies = random_studies(10);
  studies.push_back(paper_study());
  const std::vector<RunSummary> scalar = scalar_runs(studies);
  for (const std::string& target : available_lanes_targets()) {
    const TargetRestriction only(target);
    ASSERT_TRUE(only.ok) << target;
    EXPECT_EQ(lanes_target().name, target);
    const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
    for (std::size_t i = 0; i < studies.size(); ++i)
      expect_identical(lanes[i], scalar[i], target + ", study " + std::to_string(i));
    // Each target's vector maths (pow-inl.h's pow, Highway's Sin and Cos) on the paper
    // study: within the bounds.
    const std::vector<RunSummary> vector = simulate_batch(std::vector<Study>{paper_study()});
    expect_close(vector[0], scalar.back(), target + ", vector maths, paper study");
  }
}

TEST(Lanes, VectorMathsAgreeWithTheScalarPathWithinTheLoopsSensitivity) {
  // The paper's study, with both filter signs: within the bounds outright.
  std::vector<Study> paper = {paper_study(), paper_study()};
  paper[1].simulation.filter_sign = control::FilterSign::kImplicit;
  const std::vector<RunSummary> paper_lanes = simulate_batch(paper);
  for (std::size_t i = 0; i < paper.size(); ++i)
    expect_close(paper_lanes[i], scalar_run(paper[i]), "paper study " + std::to_string(i));

  // Random studies: the same status always. The bounds hold except where the loop itself is
  // that sensitive (a band crossing a sample earlier, a peak torque set by where the chattering
  // happens to flip, Remark 7's difference quotient): not much more often than a last-bit
  // change of the scalar path's maths leaves them. Which studies those are, and by how much, changes
  // with any last bit (a 1-ulp nudge, std::pow in the lanes, another vector pow each pick
  // other studies), so the test counts them and caps them rather than naming them.
  const std::vector<Study> studies = random_studies(120);
  const std::vector<RunSummary> scalar = scalar_runs(studies);
  const std::vector<RunSummary> lanes = simulate_batch(studies);
  BatchOptions nudged;
  nudged.lane_maths = LaneMaths::kScalarNudged;
  const std::vector<RunSummary> ulp = simulate_batch(studies, nudged);
  int sensitive = 0;
  for (std::size_t i = 0; i < studies.size(); ++i) {
    SCOPED_TRACE("study " + std::to_string(i));
    EXPECT_STREQ(status(lanes[i]), status(scalar[i]));
    const double d = departure(lanes[i], scalar[i]);
    ASSERT_TRUE(std::isfinite(d)) << "a subsystem settles on one path only";
    if (d <= 1.0) continue;
    ++sensitive;
    // Beyond the bounds: still within 1000 of them (peaks and ITAE within 1e-3 relative,
    // settling within 1 s, as a band crossing at another excursion of the chattering).
    EXPECT_LE(d, 1000.0) << "far beyond the bounds";
  }
  // How many may be that sensitive: as many as a last-bit change of the scalar path's maths
  // leaves beyond the bounds on the same studies, on the same machine, within the two counts'
  // Poisson spread (3 sd of their difference); no rate measured on one SIMD target enters.
  // (results/lanes/accuracy.csv measured 14 of 401 on AVX-512, 3.5%.)
  int nudged_sensitive = 0;
  for (std::size_t i = 0; i < studies.size(); ++i) nudged_sensitive += departure(ulp[i], scalar[i]) > 1.0 ? 1 : 0;
  EXPECT_LE(sensitive, nudged_sensitive + 3.0 * std::sqrt(sensitive + nudged_sensitive + 1.0))
      << sensitive << " of " << studies.size() << " random studies beyond the bounds, against " << nudged_sensitive
      << " under a 1-ulp nudge";
}

TEST(Lanes, LanesThatEndEarlyDoNotDisturbTheOthers) {
  // One structure, so that all share a group: a normal run, one that diverges (a divergence
  // limit below the initial speed), one whose torque overflows at once (no actuator limit), and
  // runs given up at 2 s (the batch's give_up_after) while still outside their bands.
  // Twelve runs, so that a second group (on targets of 8 lanes or fewer) has endings too.
  // The same with every imperfection on (lanes of different delays, jitters and noise).
  for (const bool imperfect : {false, true}) {
  SCOPED_TRACE(imperfect ? "with imperfections" : "without imperfections");
  std::vector<Study> studies;
  for (std::uint64_t i = 0; i < 12; ++i)
    studies.push_back(imperfect ? with_imperfections(random_study(100 + i, 0), 100 + i) : random_study(100 + i, 0));
  for (const std::size_t j : {1, 9}) studies[j].simulation.divergence_limit = 5.0;  // |ut1| ~ 6: at once
  for (const std::size_t j : {2, 10}) studies[j].simulation.divergence_limit = 10.0;  // later, as x1 grows
  studies[3].gains.sub1.l = {1.0, 1e308};  // tau1 overflows: diverged before the first add
  studies[3].tau_max = {INFINITY, INFINITY};
  const BatchPlan plan = plan_batch(studies);
  ASSERT_TRUE(plan.scalar.empty());
  for (const double give_up : {std::numeric_limits<double>::infinity(), 2.0}) {
    BatchOptions o = scalar_maths();
    o.give_up_after = give_up;
    const std::vector<RunSummary> lanes = simulate_batch(studies, o);
    for (std::size_t i = 0; i < studies.size(); ++i) {
      RunControl c;
      c.give_up_after = give_up;
      expect_identical(lanes[i], scalar_run(studies[i], c), "study " + std::to_string(i));
    }
    for (const std::size_t j : {1, 9}) {
      EXPECT_TRUE(lanes[j].diverged) << j;
      ASSERT_TRUE(lanes[j].diverged_at.has_value()) << j;
      // at the first sampling instant after 0 (jitter moves it by at most its fraction)
      EXPECT_NEAR(*lanes[j].diverged_at, studies[j].simulation.control_period,
                  studies[j].imperfections.jitter * studies[j].simulation.control_period) << j;
    }
    EXPECT_TRUE(lanes[3].diverged);
    EXPECT_EQ(lanes[3].samples, 0);
    if (std::isfinite(give_up)) {
      EXPECT_TRUE(lanes[0].gave_up);
      EXPECT_TRUE(lanes[2].gave_up) << "given up at 2 s, before it would diverge";
      // the first instant past 2 s: the same one without jitter, within a period with it
      if (imperfect) {
        EXPECT_NEAR(lanes[0].t_end, lanes[2].t_end, studies[0].simulation.control_period);
      } else {
        EXPECT_EQ(lanes[0].t_end, lanes[2].t_end);
      }
    } else {
      EXPECT_FALSE(lanes[0].gave_up);
      EXPECT_FALSE(lanes[0].diverged);
      for (const std::size_t j : {2, 10}) {
        EXPECT_TRUE(lanes[j].diverged) << j;
        ASSERT_TRUE(lanes[j].diverged_at.has_value()) << j;
        EXPECT_GT(*lanes[j].diverged_at, 2.0) << j;
      }
    }
  }
  }
}

TEST(Lanes, PackingDependsOnIndicesNotThreads) {
  const std::vector<Study> studies = random_studies(37);
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::vector<RunSummary> a = simulate_batch(studies, one);
  const std::vector<RunSummary> b = simulate_batch(studies, two);
  for (std::size_t i = 0; i < studies.size(); ++i) expect_identical(a[i], b[i], "study " + std::to_string(i));
  const BatchPlan p = plan_batch(studies);
  std::size_t packed = 0;
  for (const auto& g : p.groups) {
    EXPECT_LE(g.size(), lanes_target().lanes);
    for (std::size_t m = 1; m < g.size(); ++m) {
      EXPECT_LT(g[m - 1], g[m]) << "a group holds its runs in index order";
      EXPECT_EQ(lanes_structure(studies[g[m]]), lanes_structure(studies[g[0]]));
    }
    packed += g.size();
  }
  EXPECT_EQ(packed, studies.size());
}

TEST(Lanes, ChainRunsInTheLanesAreSimulateChainsBitForBitUnderScalarMaths) {
  // Chains of two and three stages (one with a negative gain, which diverges), initial states
  // and options that differ per lane (horizons, tolerances, limits; both norms), more jobs than
  // lanes; and under the vector maths, the same outcome within the loop's sensitivity.
  const control::Lemma4Chain stable(-2.0 / 7.0, {1.2, 0.9, 1.1}, control::Lemma4Chain::beta_from_relation(3, -2.0 / 7.0));
  const control::Lemma4Chain two(-0.2, {1.0, 1.5}, control::Lemma4Chain::beta_from_relation(2, -0.2));
  const control::Lemma4Chain unstable(-2.0 / 7.0, {-0.5, 1.0, 1.0}, control::Lemma4Chain::beta_from_relation(3, -2.0 / 7.0));
  for (const control::Lemma4Chain* chain : {&stable, &two, &unstable}) {
    for (const bool homogeneous : {false, true}) {
      std::vector<ChainJob> jobs;
      for (std::uint64_t i = 0; i < 19; ++i) {
        Draws r(500 + i);
        ChainJob j;
        for (std::size_t c = 0; c < chain->size(); ++c) j.z0.push_back(r.in(-2.0, 2.0));
        j.options.step = 2e-3;
        j.options.horizon = r.in(2.0, 12.0);
        j.options.tolerance = r.in(1e-3, 1e-1);
        j.options.divergence_limit = i % 5 == 0 ? 3.0 : 1e8;
        j.options.homogeneous_norm = homogeneous;
        jobs.push_back(j);
      }
      const std::size_t lanes = lanes_target().lanes;
      for (std::size_t first = 0; first < jobs.size(); first += lanes) {
        const std::size_t count = std::min(lanes, jobs.size() - first);
        std::vector<ChainRun> out(count);
        simulate_chain_group(*chain, std::span<const ChainJob>(jobs.data() + first, count), out, LaneMaths::kScalar);
        for (std::size_t m = 0; m < count; ++m) {
          const ChainJob& j = jobs[first + m];
          const ChainRun want = simulate_chain(*chain, j.z0, j.options);
          SCOPED_TRACE("job " + std::to_string(first + m));
          EXPECT_EQ(out[m].settling_time, want.settling_time);
          EXPECT_EQ(out[m].peak_abs_u, want.peak_abs_u);
          EXPECT_EQ(out[m].diverged, want.diverged);
          EXPECT_EQ(out[m].z_end, want.z_end);
        }
      }
      const std::vector<ChainRun> vector = simulate_chains(*chain, jobs);
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        const ChainRun want = simulate_chain(*chain, jobs[i].z0, jobs[i].options);
        EXPECT_EQ(vector[i].diverged, want.diverged) << i;
        EXPECT_EQ(vector[i].settling_time.has_value(), want.settling_time.has_value()) << i;
        if (want.settling_time && vector[i].settling_time) {
          EXPECT_NEAR(*vector[i].settling_time, *want.settling_time, 1e-3) << i;
        }
      }
    }
  }
}

TEST(Lanes, AMixedBatchReturnsEverySummaryInOrder) {
  std::vector<Study> studies = random_studies(12);
  // Runs the lanes cannot take, between the others: the ISM baseline, an adaptive integrator,
  // the continuous-time mode, and one whose study asks for the scalar path.
  studies[2].law = control::Law::kIntegralSlidingMode;
  studies[5].simulation.integrator = Integrator::kDopri5;
  studies[7].simulation.mode = Mode::kContinuous;
  studies[7].imperfections = Imperfections{};  // continuous mode models no implementation
  studies[7].simulation.sign_estimate = control::SignEstimate::kOracle;
  studies[9].simulation.engine = Engine::kScalar;
  const std::vector<RunSummary> lanes = simulate_batch(studies, scalar_maths());
  const BatchPlan plan = plan_batch(studies);
  EXPECT_EQ(plan.scalar, (std::vector<std::size_t>{2, 5, 7, 9}));
  for (std::size_t i = 0; i < studies.size(); ++i) {
    const bool scalar = i == 2 || i == 5 || i == 7 || i == 9;
    EXPECT_EQ(lanes[i].lanes, !scalar) << i;
    expect_identical(lanes[i], scalar_run(studies[i]), "study " + std::to_string(i));
  }
}

TEST(Lanes, TheEngineKeyChoosesThePathAndLanesRefusesWhatItCannotRun) {
  Study s = paper_study();
  s.simulation.horizon = 5.0;
  // auto: a run alone takes the scalar path (a group of one lane costs a whole group), a batch
  // the lanes; batch_engine pins the batch's engine, so that the run alone repeats a row.
  const RunSummary automatic = simulate(s);
  EXPECT_FALSE(automatic.lanes);
  expect_identical(automatic, scalar_run(s), "alone: the scalar path");
  const RunSummary in_batch = simulate_batch(std::vector<Study>{s, s})[1];
  EXPECT_TRUE(in_batch.lanes);
  EXPECT_EQ(batch_engine(s), Engine::kLanes);
  expect_identical(simulate_as_in_batch(s), in_batch, "alone as in a batch, and in a batch");
  s.simulation.engine = Engine::kLanes;
  const RunSummary lanes = simulate(s);
  EXPECT_TRUE(lanes.lanes);
  s.simulation.engine = Engine::kScalar;
  const RunSummary scalar = simulate(s);
  EXPECT_FALSE(scalar.lanes);
  expect_close(lanes, scalar, "engine lanes against scalar");
  // auto leaves to the scalar path what the lanes cannot run; lanes refuses it.
  s.simulation.engine = Engine::kAuto;
  s.simulation.integrator = Integrator::kDopri5;
  EXPECT_FALSE(simulate(s).lanes);
  s.simulation.engine = Engine::kLanes;
  try {
    validate(s);
    FAIL() << "lanes with dopri5 must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.engine"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rk4"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)simulate_batch(std::vector<Study>{s}), InputError);
}

TEST(Lanes, ALoggedRunInTheLanesLogsWhatTheScalarPathLogs) {
  Study s = paper_study();
  s.simulation.horizon = 3.0;
  TrajectoryLog lanes, scalar;
  RunControl c;
  c.log = &lanes;
  s.simulation.engine = Engine::kLanes;
  const RunSummary a = simulate(s, c);
  c.log = &scalar;
  s.simulation.engine = Engine::kScalar;
  const RunSummary b = simulate(s, c);
  expect_close(a, b, "logged");
  ASSERT_EQ(lanes.rows.size(), scalar.rows.size());
  ASSERT_EQ(lanes.rows.size(), 301u);  // every 10th of 3000 samples, and the final one
  for (std::size_t r = 0; r < lanes.rows.size(); r += 50) {
    const TrajectoryRow& x = lanes.rows[r];
    const TrajectoryRow& y = scalar.rows[r];
    EXPECT_EQ(x.t, y.t);
    for (std::size_t c5 = 0; c5 < 5; ++c5) EXPECT_NEAR(x.x.v[c5], y.x.v[c5], 1e-9) << r;
    EXPECT_NEAR(x.u.tau1, y.u.tau1, 1e-9) << r;
    EXPECT_NEAR(x.u.tau2r, y.u.tau2r, 1e-9) << r;
    EXPECT_NEAR(x.eps1, y.eps1, 1e-9) << r;
    EXPECT_NEAR(x.ref.ddf2, y.ref.ddf2, 1e-12) << r;
    EXPECT_NEAR(x.d2, y.d2, 1e-14) << r;
  }
  // A progress callback stops the lanes as it stops the scalar path.
  s.simulation.engine = Engine::kLanes;
  s.simulation.horizon = 40.0;
  RunControl stop;
  stop.progress = [](double t) { return t < 20.0; };
  const RunSummary stopped = simulate(s, stop);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_TRUE(stopped.lanes);
  EXPECT_GE(stopped.t_end, 20.0);
  EXPECT_LT(stopped.t_end, 20.0 + kProgressStride * s.simulation.control_period);
  EXPECT_FALSE(stopped.settled);
}

}  // namespace
}  // namespace chaintune::sim
