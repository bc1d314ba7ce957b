// Cost of one 40 s run of the paper study at 1 kHz on the scalar path (summary-only, and with a
// full log), and,
// for the same number of steps, of evaluating the two Lemma 4 control laws alone: the floor
// set by the powers in sig().

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "chaintune/control/theorem5.h"
#include "chaintune/io/study_file.h"
#include "chaintune/sim/simulator.h"

namespace {

// The scalar path (simulation.engine = "scalar"): lanes_bench.cc measures the lanes.
const chaintune::sim::Study& paper_study() {
  static const chaintune::sim::Study s = [] {
    chaintune::sim::Study p =
        chaintune::io::load_study(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/paper/study.toml");
    p.simulation.engine = chaintune::sim::Engine::kScalar;
    return p;
  }();
  return s;
}

void BM_PaperRunSummaryOnly(benchmark::State& state) {
  chaintune::sim::Study s = paper_study();
  s.simulation.filter_sign = state.range(0) ? chaintune::control::FilterSign::kImplicit
                                            : chaintune::control::FilterSign::kExplicit;
  for (auto _ : state) {
    auto r = chaintune::sim::simulate(s);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * 40000);
}
BENCHMARK(BM_PaperRunSummaryOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The loop's own overhead: the paper's gains on a constant-velocity target without
// disturbances (no sin/cos in the model), same 40 000 steps.
void BM_TrigFreeRunSummaryOnly(benchmark::State& state) {
  chaintune::sim::Study s = paper_study();
  s.target = chaintune::model::Target(chaintune::model::ConstantVelocityTarget{});
  s.d1 = s.d2 = chaintune::model::Disturbance();
  for (auto _ : state) {
    auto r = chaintune::sim::simulate(s);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * 40000);
}
BENCHMARK(BM_TrigFreeRunSummaryOnly)->Unit(benchmark::kMillisecond);

void BM_PaperRunLogged(benchmark::State& state) {
  const chaintune::sim::Study& s = paper_study();
  for (auto _ : state) {
    chaintune::sim::TrajectoryLog log;
    auto r = chaintune::sim::simulate(s, &log);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_PaperRunLogged)->Unit(benchmark::kMillisecond);

void BM_PaperRunContinuous(benchmark::State& state) {
  chaintune::sim::Study s = paper_study();
  s.simulation.mode = chaintune::sim::Mode::kContinuous;
  for (auto _ : state) {
    auto r = chaintune::sim::simulate(s);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_PaperRunContinuous)->Unit(benchmark::kMillisecond);

// The two control laws alone, on the states a run visits (taken from a logged run first).
void BM_ControlLawsOnly(benchmark::State& state) {
  chaintune::sim::Study s = paper_study();
  s.simulation.log_decimation = 1;
  chaintune::sim::TrajectoryLog log;
  (void)chaintune::sim::simulate(s, &log);
  std::vector<chaintune::model::ErrorState> states;
  for (const auto& r : log.rows) states.push_back(r.z);
  states.resize(40000);
  const chaintune::control::Theorem5Controller c(s.gains, s.controller_options());
  for (auto _ : state) {
    double acc = 0.0;
    for (const auto& z : states) {
      acc += c.chain1().control(z.sub1());
      acc += c.chain2().control(z.sub2());
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * 40000);
}
BENCHMARK(BM_ControlLawsOnly)->Unit(benchmark::kMillisecond);

// The whole `chaintune simulate` process on the paper study (its run in the lanes, alone),
// summary-only (arg 0) and with --out (arg 1: summary.json, the 2.7 MB trajectory.csv and
// study.resolved.toml), so that writing the outputs is measured against the run itself.
void BM_SimulateProcess(benchmark::State& state) {
  const std::string out = "/tmp/chaintune_bench_out_" + std::to_string(::getpid());
  const std::string cmd = std::string(CHAINTUNE_BINARY) + " simulate " + CHAINTUNE_SOURCE_DIR +
                          "/studies/paper/study.toml -q" +
                          (state.range(0) ? " --force --out " + out : std::string()) +
                          " >/dev/null";
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("chaintune simulate failed");
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_SimulateProcess)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
