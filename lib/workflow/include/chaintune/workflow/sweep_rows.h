#pragma once
// The rows of a sweep (io::SweepResult, what runs.csv and summary.json write) from what its runs
// measured, and the settling range of each variant along an axis.

#include <array>
#include <vector>

#include "chaintune/io/sweep.h"
#include "chaintune/sim/nominal_chain.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::workflow {

// A closed-loop run's row.
[[nodiscard]] io::SweepResult sweep_result(const sim::Study& study, const sim::RunSummary& run);
// A kChains variant's row (sim::simulate_nominal_chains): settling, peak |u| and status only.
[[nodiscard]] io::SweepResult sweep_result(const sim::Study& study, const std::array<sim::ChainRun, 2>& chains);

// Each row's meets_claim against the sweep's claimed settling times: settled, by the claim.
void judge_claims(const io::SweepFile& sweep, std::vector<io::SweepResult>& results);

// Per variant of an axis sweep (none without an axis): see io::SettlingRange.
[[nodiscard]] std::vector<io::SettlingRange> settling_ranges(const io::SweepFile& sweep,
                                                             const std::vector<io::SweepRun>& runs,
                                                             const std::vector<io::SweepResult>& results);

}  // namespace chaintune::workflow
