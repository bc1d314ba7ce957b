// Wall time of the default tuning study (studies/tuning) end to end in the library: the aim is
// within 60 s on the 2-core machine with the lanes engine (args: threads, lanes 1 / scalar 0). One iteration: it takes about a minute.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "chaintune/control/gains.h"
#include "chaintune/io/study_file.h"
#include "chaintune/tune/objective.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/workflow/sampled.h"

namespace {

void BM_TuneDefaultStudy(benchmark::State& state) {
  const chaintune::io::StudyFile f =
      chaintune::io::load_study_file(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml");
  chaintune::tune::Options o = *f.tune;
  o.threads = static_cast<int>(state.range(0));
  chaintune::sim::Study study = f.study;  // arg 1: lanes (auto) or the scalar path
  study.simulation.engine = state.range(1) ? chaintune::sim::Engine::kAuto : chaintune::sim::Engine::kScalar;
  for (auto _ : state) {
    const auto r = chaintune::tune::tune(study, o);
    state.counters["evaluations"] = r.evaluations;
    state.counters["worst_case_s"] = r.best_eval.worst_cost;
  }
}
// The robust tuning study (studies/robust_tuning) end to end in the library, its sampled
// scenarios drawn as the command draws them: the aim is within 10 minutes on 2 cores.
void BM_TuneRobustStudy(benchmark::State& state) {
  const auto base = chaintune::io::StudyTemplate::load(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml");
  const chaintune::io::StudyFile& f = base.nominal();
  chaintune::tune::Options o = *f.tune;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto sampled = chaintune::workflow::sampled_studies(base, o);
    const auto r = chaintune::tune::tune(f.study, o, {}, sampled);
    state.counters["evaluations"] = r.evaluations;
    state.counters["value_s"] = r.best_eval.value;
  }
}
// Candidates a second on the robust study (W of its 38 deterministic scenarios and its 256
// sampled ones), for one generation of 10 candidates around the committed robust design (each
// free gain scaled by 0.8 to 1.25, a fixed pattern): arg 0 one candidate at a time (evaluate(),
// as an NLopt search calls it), 1 the generation as one batch without racing, 2 with racing.
// Nothing is given up, so the three judge the same runs but for what racing skips.
void BM_RobustGenerationEvaluation(benchmark::State& state) {
  namespace tune = chaintune::tune;
  const std::string dir = std::string(CHAINTUNE_SOURCE_DIR);
  const auto base = chaintune::io::StudyTemplate::load(dir + "/studies/robust_tuning/study.toml",
                                                      chaintune::io::gain_overrides_from(dir + "/results/robust_tuning/tuned.toml"));
  const chaintune::io::StudyFile& f = base.nominal();
  tune::Options o = *f.tune;
  o.threads = 2;
  o.racing = state.range(0) == 2;
  const auto sampled = chaintune::workflow::sampled_studies(base, o);
  const std::vector<tune::Scenario> w = tune::deterministic_scenarios(f.study, o.adversary);
  std::vector<chaintune::control::Theorem5Gains> gains;
  for (int c = 0; c < 10; ++c) {
    chaintune::control::Theorem5Gains g = f.study.gains;
    for (std::size_t i = 0; i < o.free.size(); ++i) {
      const double scale = std::pow(1.25, std::sin(1.7 * (c + 1) * (i + 1)));  // in [0.8, 1.25]
      const double v = chaintune::control::get_gain(g, o.free[i].name) * scale;
      chaintune::control::set_gain(g, o.free[i].name, std::clamp(v, o.free[i].lo, o.free[i].hi));
    }
    gains.push_back(g);
  }
  for (auto _ : state) {
    if (state.range(0) == 0) {
      for (const auto& g : gains) benchmark::DoNotOptimize(tune::evaluate(f.study, g, w, o, INFINITY, sampled));
    } else {
      benchmark::DoNotOptimize(tune::evaluate_generation(f.study, gains, w, o, INFINITY, sampled));
    }
  }
  state.counters["candidates_per_s"] =
      benchmark::Counter(static_cast<double>(gains.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RobustGenerationEvaluation)->Arg(0)->Arg(1)->Arg(2)->Iterations(2)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK(BM_TuneRobustStudy)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK(BM_TuneDefaultStudy)->Args({1, 1})->Args({2, 1})->Args({2, 0})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
