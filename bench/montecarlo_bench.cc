// The Monte Carlo engine on the paper scenario (40 s horizon, 1 kHz control): the aim is
// 10,000 samples within 15 s on the 2-core machine with the lanes engine (args: samples,
// threads, lanes 1 / scalar 0; the scalar path on 2000 samples for comparison). Samples vary the initial state and the disturbances (studies built in
// code, as the engine's callers do after loading).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"

namespace {

void BM_MonteCarloPaperScenario(benchmark::State& state) {
  const chaintune::sim::Study base =
      chaintune::io::load_study(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/paper/study.toml");
  chaintune::montecarlo::Options o;
  o.samples = state.range(0);
  o.threads = static_cast<int>(state.range(1));
  const auto engine = state.range(2) ? chaintune::sim::Engine::kAuto : chaintune::sim::Engine::kScalar;
  o.vary = {{"initial.e1", chaintune::montecarlo::Distribution::uniform(2.0, 3.0)},
            {"initial.ut1", chaintune::montecarlo::Distribution::uniform(5.5, 6.5)},
            {"d2.amplitude", chaintune::montecarlo::Distribution::uniform(-0.3, 0.3)}};
  const auto make = [&base, engine](long, const std::vector<double>& d) {
    chaintune::sim::Study s = base;
    s.simulation.engine = engine;
    s.initial.e1 = d[0];
    s.initial.ut1 = d[1];
    s.d2 = chaintune::model::Disturbance(chaintune::model::SineDisturbance{0.0, d[2], 1.0, 0.0});
    return s;
  };
  for (auto _ : state) {
    long rows = 0;
    (void)chaintune::montecarlo::run(o, 0, 0, make, [&rows](const auto& c) { rows += static_cast<long>(c.size()); });
    benchmark::DoNotOptimize(rows);
  }
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(o.samples), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MonteCarloPaperScenario)
    ->Args({10000, 1, 1})
    ->Args({10000, 2, 1})
    ->Args({2000, 2, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The command a user runs, end to end: `chaintune montecarlo studies/robustness/study.toml
// --samples N --threads T` (all 21 varied quantities; its verification, report and figures
// included), with the lanes engine (second arg 1) on 1 and 2 threads (third arg) and, on fewer
// samples, on the scalar path (second arg 0).
void BM_RobustnessStudyCommand(benchmark::State& state) {
  const std::string out = "/tmp/chaintune_bench_mc_" + std::to_string(::getpid());
  const std::string cmd = std::string(CHAINTUNE_BINARY) + " montecarlo " + CHAINTUNE_SOURCE_DIR +
                          "/studies/robustness/study.toml --samples " + std::to_string(state.range(0)) +
                          " --threads " + std::to_string(state.range(2)) + " -q --force --out " + out +
                          (state.range(1) ? "" : " --set 'simulation.engine=\"scalar\"'") + " >/dev/null";
  for (auto _ : state)
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("chaintune montecarlo failed");
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RobustnessStudyCommand)
    ->Args({10000, 1, 2})
    ->Args({10000, 1, 1})
    ->Args({2000, 0, 2})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
