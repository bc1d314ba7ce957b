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

// The same sixteen runs on the scalar path and in the lanes on one target, one thread, taken in
// turn in every iteration so that a shared machine's drift hits both alike. Counters: the
// milliseconds per run of each, and the speed-up (their ratio).
void BM_Lanes(benchmark::State& state, const std::string& target) {
  if (!chaintune::sim::restrict_lanes_target(target)) {
    state.SkipWithError(("no target " + target).c_str());
    return;
  }
  state.SetLabel(chaintune::sim::lanes_label());
  const auto scalar = paper_runs(chaintune::sim::Engine::kScalar);
  const auto lanes = paper_runs(chaintune::sim::Engine::kLanes);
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
  const double runs = static_cast<double>(state.iterations()) * kRuns;
  state.counters["scalar_ms"] = 1e3 * scalar_s / runs;
  state.counters["lanes_ms"] = 1e3 * lanes_s / runs;
  state.counters["speedup"] = scalar_s / lanes_s;
  chaintune::sim::restrict_lanes_target("");
}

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
