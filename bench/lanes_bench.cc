// The lanes engine against the scalar path on the same runs: eight 40 s runs of the paper study
// at 1 kHz (initial e1 spread by 1 mm), one thread, on every SIMD target this CPU has (runtime
// dispatch restricted to each in turn), and the vector sig() against std::pow.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "chaintune/core/math.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"

namespace {

constexpr int kRuns = 8;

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

// Seconds per run, as Google Benchmark's "per_run" counter.
void count_runs(benchmark::State& state, int runs) {
  state.counters["per_run"] = benchmark::Counter(runs, benchmark::Counter::kIsIterationInvariantRate |
                                                           benchmark::Counter::kInvert);
}

void BM_PaperScalar(benchmark::State& state) {
  const auto runs = paper_runs(chaintune::sim::Engine::kScalar);
  chaintune::sim::BatchOptions one;
  one.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(chaintune::sim::simulate_batch(runs, one));
  count_runs(state, kRuns);
}
BENCHMARK(BM_PaperScalar)->Unit(benchmark::kMillisecond);

void BM_PaperLanes(benchmark::State& state, const std::string& target) {
  if (!chaintune::sim::restrict_lanes_target(target)) {
    state.SkipWithError(("no target " + target).c_str());
    return;
  }
  state.SetLabel(chaintune::sim::lanes_label());
  const auto runs = paper_runs(chaintune::sim::Engine::kLanes);
  chaintune::sim::BatchOptions one;
  one.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(chaintune::sim::simulate_batch(runs, one));
  count_runs(state, kRuns);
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

// One BM_PaperLanes per target the CPU has, best first.
const bool registered = [] {
  for (const std::string& t : chaintune::sim::available_lanes_targets())
    benchmark::RegisterBenchmark(("BM_PaperLanes/" + t).c_str(), BM_PaperLanes, t)->Unit(benchmark::kMillisecond);
  benchmark::AddCustomContext("lanes_target", chaintune::sim::lanes_label());
  return true;
}();

}  // namespace
