#include "chaintune/workflow/sampled.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>

namespace chaintune::workflow {

namespace {
// The stream of the tuner's sampled scenarios ("tunesamp"), mixed with the tune seed.
constexpr std::uint64_t kTuneSampledStream = 0x74756e6573616d70ULL;
}  // namespace

montecarlo::Options tune_sampled_class(const io::StudyFile& file, const tune::Options& o) {
  montecarlo::Options mc = file.montecarlo ? *file.montecarlo : montecarlo::Options{};
  if (!file.tune_sampled_vary.empty()) mc.vary = file.tune_sampled_vary;
  mc.samples = std::max<long>(1, o.sampled_samples);
  mc.seed = kTuneSampledStream ^ static_cast<std::uint64_t>(o.seed);
  mc.threads = o.threads;
  return mc;
}

std::string_view tune_sampled_vary_key(const io::StudyFile& file) {
  return file.tune_sampled_vary.empty() ? kMonteCarloVary : "tune.sampled.vary";
}

io::StudyFile sample_study(const io::StudyTemplate& base, const montecarlo::Options& options, long index,
                           const std::vector<double>& drawn, std::string_view vary_key) {
  std::vector<std::string> keys;
  keys.reserve(options.vary.size());
  for (const montecarlo::Varied& v : options.vary) keys.push_back(v.key);
  try {
    return base.with(keys, drawn);
  } catch (const InputError& e) {
    throw e.prefixed(base.name() + ": " + std::string(vary_key) + ": sample " + std::to_string(index) +
                     " makes a study the loader refuses");
  }
}

io::StudyFile sample_study(const io::StudyTemplate& base, const montecarlo::Options& options, long index,
                           std::string_view vary_key) {
  return sample_study(base, options, index, montecarlo::draws(options, index), vary_key);
}

std::vector<sim::Study> sampled_studies(const io::StudyTemplate& base, const tune::Options& o,
                                        const std::function<bool(long done, long total)>& progress) {
  if (o.sampled_samples <= 0) return {};
  const montecarlo::Options mc = tune_sampled_class(base.nominal(), o);
  const std::string_view vary_key = tune_sampled_vary_key(base.nominal());
  const auto total = static_cast<std::size_t>(o.sampled_samples);
  std::vector<sim::Study> out(total);
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  constexpr std::size_t kChunk = 256;  // a stop is seen within one chunk
  for (std::size_t from = 0; from < total; from += kChunk) {
    const std::size_t to = std::min(total, from + kChunk);
    arena.execute([&] {
      tbb::parallel_for(from, to, [&](std::size_t j) { out[j] = sample_study(base, mc, static_cast<long>(j), vary_key).study; });
    });
    if (progress && !progress(static_cast<long>(to), static_cast<long>(total))) {
      out.resize(to);
      break;
    }
  }
  return out;
}

}  // namespace chaintune::workflow
