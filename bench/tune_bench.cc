// Wall time of the default tuning study (studies/tuning) end to end in the library: the aim is
// within 60 s on the 2-core machine with the lanes engine (args: threads, lanes 1 / scalar 0). One iteration: it takes about a minute.

#include <benchmark/benchmark.h>

#include "chaintune/io/study_file.h"
#include "chaintune/tune/tuner.h"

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
    const auto sampled = chaintune::io::sampled_studies(base, o);
    const auto r = chaintune::tune::tune(f.study, o, {}, sampled);
    state.counters["evaluations"] = r.evaluations;
    state.counters["value_s"] = r.best_eval.value;
  }
}
BENCHMARK(BM_TuneRobustStudy)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK(BM_TuneDefaultStudy)->Args({1, 1})->Args({2, 1})->Args({2, 0})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
