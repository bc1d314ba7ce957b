#pragma once
// The tuner's sampled scenarios ([tune.sampled]): the class they are drawn from, with a stream of
// its own, and the studies drawn from the study's template across cores.

#include <functional>
#include <string_view>
#include <vector>

#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/study.h"
#include "chaintune/tune/options.h"

namespace chaintune::workflow {

// Sample `index` of a class: the template with every key of options.vary set to `drawn`, its
// draws (montecarlo::draws(options, index), drawn when not given). Throws InputError naming the
// file, `vary_key` (the table the class is stated in) and the sample when the loader refuses the
// study it makes: the Monte Carlo, its certificate, the tuner's sampled scenarios and the
// pipeline's checks all say it so.
[[nodiscard]] io::StudyFile sample_study(const io::StudyTemplate& base, const montecarlo::Options& options, long index,
                                         const std::vector<double>& drawn, std::string_view vary_key);
[[nodiscard]] io::StudyFile sample_study(const io::StudyTemplate& base, const montecarlo::Options& options, long index,
                                         std::string_view vary_key);

// The class [tune.sampled] draws from: [tune.sampled.vary] or the [montecarlo] section's vary,
// with a seed of its own made from the tune seed, so that neither a Monte Carlo of the study
// nor the tuner's certificate draws the same samples.
[[nodiscard]] montecarlo::Options tune_sampled_class(const io::StudyFile& file, const tune::Options& options);
// The table that class is stated in: "tune.sampled.vary", or "montecarlo.vary".
[[nodiscard]] std::string_view tune_sampled_vary_key(const io::StudyFile& file);
// The table a Monte Carlo's class is stated in.
inline constexpr std::string_view kMonteCarloVary = "montecarlo.vary";
// The tuner's sampled scenarios: samples 0 .. tune.sampled.samples - 1 of that class, drawn
// once (in parallel, each the same for any thread count).
// `progress` is told how many are drawn (every 256); false from it stops the drawing, and
// the list then comes back short.
[[nodiscard]] std::vector<sim::Study> sampled_studies(const io::StudyTemplate& base, const tune::Options& options,
                                                      const std::function<bool(long done, long total)>& progress = {});

}  // namespace chaintune::workflow
