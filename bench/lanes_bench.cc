// The lanes engine against the scalar path on the same runs: sixteen 40 s runs of the paper study
// at 1 kHz (initial e1 spread by 1 mm), one thread, on every SIMD target this CPU has (runtime
// dispatch restricted to each in turn); a run alone in the lanes; the vector sig() against
// std::pow.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "chaintune/core/math.h"
#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"

namespace {

constexpr int kRuns = 16;

std::vector<chaintune::sim::Study> paper_runs(chaintune::sim::Engine engine) {
  const chaintune::sim::Study base =
      chaintune::io::load_study(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/paper/study.toml");
  std::vector<chaintune::sim::Study> runs(kRuns, base);
  for (int i = 0; i < kRuns; ++i) {
    runs[static_cast<std::size_t>(i)].initial.e1 += 1e-3 * i;
    runs[static_cast<std::size_t>(i)].simulation.engine = engine;
  }
  return runs;
}

// Both batches, one thread, in turn in every iteration so that a shared machine's drift hits
// both alike; the iteration time is the lanes'. Counters: milliseconds per run of each, and the
// speed-up (their ratio).
void time_engines_in_turn(benchmark::State& state, const std::vector<chaintune::sim::Study>& scalar,
                          const std::vector<chaintune::sim::Study>& lanes) {
  chaintune::sim::BatchOptions one;
  one.threads = 1;
  using Clock = std::chrono::steady_clock;
  double scalar_s = 0.0, lanes_s = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(chaintune::sim::simulate_batch(scalar, one));
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(chaintune::sim::simulate_batch(lanes, one));
    const auto t2 = Clock::now();
    scalar_s += std::chrono::duration<double>(t1 - t0).count();
    lanes_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
  }
  const double runs = static_cast<double>(state.iterations()) * static_cast<double>(scalar.size());
  state.counters["scalar_ms"] = 1e3 * scalar_s / runs;
  state.counters["lanes_ms"] = 1e3 * lanes_s / runs;
  state.counters["speedup"] = scalar_s / lanes_s;
}

// The same sixteen runs on the scalar path and in the lanes on one target, one thread, taken in
// turn in every iteration so that a shared machine's drift hits both alike. Counters: the
// milliseconds per run of each, and the speed-up (their ratio).
void BM_Lanes(benchmark::State& state, const std::string& target) {
  if (!chaintune::sim::restrict_lanes_target(target)) {
    state.SkipWithError(("no target " + target).c_str());
    return;
  }
  state.SetLabel(chaintune::sim::lanes_label());
  time_engines_in_turn(state, paper_runs(chaintune::sim::Engine::kScalar), paper_runs(chaintune::sim::Engine::kLanes));
  chaintune::sim::restrict_lanes_target("");
}

// The first n samples of studies/robustness (every varied quantity: periods, jitter, delay,
// noise, input gains, torque limits...), built as `chaintune montecarlo` builds them.
std::vector<chaintune::sim::Study> robustness_samples(std::size_t n, chaintune::sim::Engine engine) {
  const auto base = chaintune::io::StudyTemplate::load(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robustness/study.toml");
  const chaintune::montecarlo::Options o = *base.nominal().montecarlo;
  std::vector<std::string> keys;
  for (const auto& v : o.vary) keys.push_back(v.key);
  std::vector<chaintune::sim::Study> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(base.with(keys, chaintune::montecarlo::draws(o, static_cast<long>(i))).study);
    out.back().simulation.engine = engine;
  }
  return out;
}

// 48 robustness samples on the scalar path and in the lanes, one thread, in turn in every
// iteration (both engines in the same run): milliseconds per sample and the speed-up.
void BM_RobustnessSamples(benchmark::State& state) {
  time_engines_in_turn(state, robustness_samples(48, chaintune::sim::Engine::kScalar),
                       robustness_samples(48, chaintune::sim::Engine::kLanes));
  state.SetLabel(chaintune::sim::lanes_label());
}
BENCHMARK(BM_RobustnessSamples)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

// One run alone: in the lanes (a group of one lane), what `chaintune simulate` pays, and on the
// scalar path, in turn.
void BM_PaperAloneLanesAgainstScalar(benchmark::State& state) {
  const auto lanes = paper_runs(chaintune::sim::Engine::kLanes);
  const auto scalar = paper_runs(chaintune::sim::Engine::kScalar);
  using Clock = std::chrono::steady_clock;
  double scalar_s = 0.0, lanes_s = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(chaintune::sim::simulate(scalar[0]));
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(chaintune::sim::simulate(lanes[0]));
    const auto t2 = Clock::now();
    scalar_s += std::chrono::duration<double>(t1 - t0).count();
    lanes_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
  }
  state.counters["alone_over_scalar"] = lanes_s / scalar_s;
  state.SetLabel(chaintune::sim::lanes_label());
}
BENCHMARK(BM_PaperAloneLanesAgainstScalar)->UseManualTime()->MinTime(1.0)->Unit(benchmark::kMillisecond);

// One run alone in the lanes (a group of one lane): what `chaintune simulate` pays.
void BM_PaperLaneAlone(benchmark::State& state) {
  const auto runs = paper_runs(chaintune::sim::Engine::kLanes);
  for (auto _ : state) benchmark::DoNotOptimize(chaintune::sim::simulate(runs[0]));
  state.SetLabel(chaintune::sim::lanes_label());
}
BENCHMARK(BM_PaperLaneAlone)->Unit(benchmark::kMillisecond);

// sig(x)^a on 65536 values: std::pow one at a time, and the lanes' vector form.
std::vector<double> sig_inputs(double scale) {
  std::vector<double> v(1 << 16);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = scale * std::sin(0.37 * static_cast<double>(i));
  return v;
}

void BM_SigScalar(benchmark::State& state) {
  const auto x = sig_inputs(3.0), a = sig_inputs(0.2);
  std::vector<double> out(x.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = chaintune::sig(x[i], 0.7 + a[i]);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(x.size()));
}
BENCHMARK(BM_SigScalar);

void BM_SigLanes(benchmark::State& state) {
  const auto x = sig_inputs(3.0);
  auto a = sig_inputs(0.2);
  for (double& v : a) v += 0.7;
  std::vector<double> out(x.size());
  for (auto _ : state) {
    chaintune::sim::lanes_sig(x, a, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(x.size()));
  state.SetLabel(chaintune::sim::lanes_label());
}
BENCHMARK(BM_SigLanes);

// The same with one exponent for all, as the law's powers are: through its tables (PowFixed).
void BM_SigLanesOneExponent(benchmark::State& state) {
  const auto x = sig_inputs(3.0);
  std::vector<double> out(x.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(chaintune::sim::lanes_sig_fixed(x, 1.4, out));
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(x.size()));
  state.SetLabel(chaintune::sim::lanes_label());
}
BENCHMARK(BM_SigLanesOneExponent);

// One BM_Lanes per target the CPU has, best first (the time shown is the lanes' sixteen runs).
const bool registered = [] {
  for (const std::string& t : chaintune::sim::available_lanes_targets())
    benchmark::RegisterBenchmark(("BM_Lanes/" + t).c_str(), BM_Lanes, t)
        ->UseManualTime()
        ->MinTime(2.0)
        ->Unit(benchmark::kMillisecond);
  benchmark::AddCustomContext("lanes_target", chaintune::sim::lanes_label());
  return true;
}();

}  // namespace
