#pragma once
// The lanes engine: closed-loop runs advanced in lock-step, one per SIMD lane of double. It
// runs the same kernel as the scalar path (chaintune/kernel/loop-inl.h), compiled once per
// SIMD target with Google Highway and chosen at run time for the CPU (AVX-512, AVX2, SSE4, ...).
// simulate_batch() packs the runs it can into lane groups and runs the rest on the scalar path.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/core/error.h"
#include "chaintune/sim/nominal_chain.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::sim {

// The SIMD target runtime dispatch chose, and how many runs a lane group holds on it.
struct LanesTarget {
  std::string name;  // Highway's name: "AVX3" (AVX-512), "AVX2", "SSE4", "EMU128", ...
  std::size_t lanes = 1;
};
[[nodiscard]] LanesTarget lanes_target();
// "AVX3, 8 lanes of double": the target, for reports.
[[nodiscard]] std::string lanes_label();
// Which engine ran a run: "lanes (AVX3, 8 lanes of double)" or "scalar".
[[nodiscard]] std::string engine_label(const RunSummary& run);

// Restricts dispatch to the target named (as LanesTarget::name) for comparisons and tests; ""
// restores every target the CPU has. False (and nothing changes) when the CPU or this build
// lacks it. Not thread-safe: call it while no batch runs.
bool restrict_lanes_target(std::string_view name);
// The targets this build can dispatch to on this CPU, best first.
[[nodiscard]] std::vector<std::string> available_lanes_targets();

// Why a study's run cannot go in a lane, in words for an error message ("an adaptive
// integrator; the lanes integrate with rk4"); nullopt when it can. Lanes run the Theorem 5 law in
// sampled mode with RK4, every imperfection included (docs/simulation.md lists what they do not
// run, and why).
[[nodiscard]] std::optional<std::string> lanes_unsupported(const Study& study);

// The engine a batch (simulate_batch) runs the study on: the lanes for "auto" where they can
// run it, else the scalar path. A study written with it (worst/k.toml of a Monte Carlo or a
// tuning) replays its row exactly even alone, where "auto" takes the scalar path.
[[nodiscard]] Engine batch_engine(const Study& study);
// simulate() on the engine a batch would take: a run alone whose numbers must be a batch row's
// (the tuner's adversary, a figure's trajectory of a sweep or Monte Carlo row).
[[nodiscard]] RunSummary simulate_as_in_batch(Study study, const RunControl& control = {});

// Throws InputError at `where` when the study asks for the lanes engine (simulation.engine =
// "lanes") and the lanes cannot run it.
void check_engine(const Study& study, const SourceLocation& where);

// Runs whose studies have equal structures may share a lane group: the same target and
// disturbance kinds (and number of sine terms), mode, integrator, substeps, period, horizon,
// sign estimate, filter sign, and which components of the measurement noise are > 0 (they fix
// the order of its draws). They may differ in any number: gains, initial state, target and
// disturbance parameters, the noise's amplitudes, torque limits, input gains, metrics options.
[[nodiscard]] std::string lanes_structure(const Study& study);

// How the lanes evaluate pow, sin and cos: vector functions (pow-inl.h's: the law's powers from
// their exponents' tables, within 4 ulp of the exact power, any other within 2 ulp; Highway's
// Sin and Cos, within 3 ulp), or the C library's lane by lane, which
// makes the lanes bit-identical with the scalar path (the test of the lane logic itself), or
// that with every result 1 ulp larger: the loop's own sensitivity to last-bit differences,
// against which the vector maths are judged (tests/sim/lanes_test.cc, docs/simulation.md, "Lanes engine").
enum class LaneMaths { kVector, kScalar, kScalarNudged };

// The lanes' sig(x)^a = sign(x) |x|^a on the chosen target, element by element (for tests and
// benchmarks of the maths on its own).
void lanes_sig(std::span<const double> x, std::span<const double> a, std::span<double> out,
               LaneMaths maths = LaneMaths::kVector);

// The same with one exponent for every element, as the lane groups evaluate the law's powers:
// through the exponent's tables (pow-inl.h's PowFixed, within 4 ulp measured) when it is in
// (0, 7] and the target has vectors with a fused multiply-add, as the return value says; else
// as lanes_sig.
bool lanes_sig_fixed(std::span<const double> x, double a, std::span<double> out);

// Runs up to lanes_target().lanes studies in lock-step; out[i] is the summary of studies[i].
// Each must be lanes-supported and all must share one structure (std::invalid_argument
// otherwise). A lane that ends early (diverged, or given up after control.give_up_after) is
// masked off and its summary taken there; the group ends when all its lanes have. control.log
// receives the trajectory of studies[0]; control.progress may stop the whole group.
void simulate_lane_group(std::span<const Study* const> studies, std::span<RunSummary> out,
                         const RunControl& control = {}, LaneMaths maths = LaneMaths::kVector);

// Runs of one Lemma 4 chain (nominal_chain.h) from up to lanes_target().lanes initial states in
// lock-step, each with its own options of one step and one choice of norm; out[i] is what
// simulate_chain(chain, jobs[i]) gives (bit for bit under LaneMaths::kScalar).
void simulate_chain_group(const control::Lemma4Chain& chain, std::span<const ChainJob> jobs, std::span<ChainRun> out,
                          LaneMaths maths = LaneMaths::kVector);

}  // namespace chaintune::sim
