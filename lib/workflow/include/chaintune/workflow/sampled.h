#pragma once
// The tuner's sampled scenarios ([tune.sampled]): the class they are drawn from, with a stream of
// its own, and the studies drawn from the study's template across cores.

#include <functional>
#include <vector>

#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/study.h"
#include "chaintune/tune/options.h"

namespace chaintune::workflow {

// Sample `index` of a class: the template with every key of options.vary set to its draws
// (montecarlo::draws). Throws InputError naming the file and the sample when the loader refuses
// the study it makes.
[[nodiscard]] io::StudyFile sample_study(const io::StudyTemplate& base, const montecarlo::Options& options, long index);

// The class [tune.sampled] draws from: [tune.sampled.vary] or the [montecarlo] section's vary,
// with a seed of its own made from the tune seed, so that neither a Monte Carlo of the study
// nor the tuner's certificate draws the same samples.
[[nodiscard]] montecarlo::Options tune_sampled_class(const io::StudyFile& file, const tune::Options& options);
// The tuner's sampled scenarios: samples 0 .. tune.sampled.samples - 1 of that class, drawn
// once (in parallel, each the same for any thread count).
// `progress` is told how many are drawn (every 256); false from it stops the drawing, and
// the list then comes back short.
[[nodiscard]] std::vector<sim::Study> sampled_studies(const io::StudyTemplate& base, const tune::Options& options,
                                                      const std::function<bool(long done, long total)>& progress = {});

}  // namespace chaintune::workflow
