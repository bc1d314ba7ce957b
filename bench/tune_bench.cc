// Wall time of the default tuning study (studies/tuning) end to end in the library: the
// issue's aim is within 3 minutes on the 2-core machine. One iteration: it takes about a minute.

#include <benchmark/benchmark.h>

#include "chaintune/io/study_file.h"
#include "chaintune/tune/tuner.h"

namespace {

void BM_TuneDefaultStudy(benchmark::State& state) {
  const chaintune::io::StudyFile f =
      chaintune::io::load_study_file(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml");
  chaintune::tune::Options o = *f.tune;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto r = chaintune::tune::tune(f.study, o);
    state.counters["evaluations"] = r.evaluations;
    state.counters["worst_case_s"] = r.best_eval.worst_cost;
  }
}
BENCHMARK(BM_TuneDefaultStudy)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
