#include "chaintune/sim/nominal_chain.h"

#include <algorithm>
#include <cmath>

#include "chaintune/core/error.h"
#include <oneapi/tbb/parallel_for.h>

#include <map>
#include <utility>

#include "chaintune/kernel/kernel.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/sim/metrics.h"
#include "chaintune/sim/study.h"

namespace chaintune::sim {

namespace {
using ChainVector = std::array<double, control::Lemma4Chain::kMaxLength>;

struct ChainSystem {
  const control::Lemma4Chain* chain;
  void operator()(const ChainVector& z, ChainVector& dz, double /*t*/) const {
    const std::size_t n = chain->size();
    for (std::size_t i = 0; i + 1 < n; ++i) dz[i] = z[i + 1];
    dz[n - 1] = chain->control(std::span<const double>(z.data(), n));
    for (std::size_t i = n; i < dz.size(); ++i) dz[i] = 0.0;
  }
};
}  // namespace

void ChainRunOptions::validate() const {
  auto require = [](bool ok, const char* key, const std::string& expected, double got) {
    if (!ok) throw InputError({"", 0, key}, expected, format_number(got));
  };
  require(step > 0 && std::isfinite(step), "chain.step", "a finite number > 0", step);
  require(horizon > 0 && std::isfinite(horizon), "chain.horizon", "a finite number > 0", horizon);
  require(horizon / step <= kMaxSteps, "chain.step",
          "at most " + format_number(kMaxSteps) + " steps (horizon / step)",
          horizon / step);
  require(tolerance > 0, "chain.tolerance", "a number > 0", tolerance);
  require(divergence_limit > 0, "chain.divergence_limit", "a number > 0", divergence_limit);
}

double homogeneous_norm(const control::Lemma4Chain& chain, std::span<const double> z) {
  double m = 0.0;
  for (std::size_t i = 0; i < chain.size(); ++i)
    m = std::max(m, std::pow(std::fabs(z[i]), 1.0 / chain.r()[i]));
  return m;
}

ChainRun simulate_chain(const control::Lemma4Chain& chain, std::span<const double> z0,
                        const ChainRunOptions& o) {
  o.validate();
  const std::size_t n = chain.size();
  ChainVector z{};
  std::copy_n(z0.begin(), n, z.begin());
  const ChainSystem sys{&chain};
  SettlingTracker settle(o.tolerance);
  ChainRun run;
  const long steps = std::lround(o.horizon / o.step);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * o.step;
    const std::span<const double> zs(z.data(), n);
    double norm = 0.0;
    if (o.homogeneous_norm) {
      norm = homogeneous_norm(chain, zs);
    } else {
      for (std::size_t i = 0; i < n; ++i) norm = std::max(norm, std::fabs(z[i]));
    }
    settle.add(t, norm);
    run.peak_abs_u = std::max(run.peak_abs_u, std::fabs(chain.control(zs)));
    if (k == steps) break;
    kernel::rk4_step(sys, z, t, o.step);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(z[i]) || std::fabs(z[i]) > o.divergence_limit) {
        run.diverged = true;
        run.z_end = z;
        return run;
      }
    }
  }
  run.settling_time = settle.settling_time();
  run.z_end = z;
  return run;
}

std::vector<ChainRun> simulate_chains(const control::Lemma4Chain& chain, std::span<const ChainJob> jobs) {
  for (const ChainJob& j : jobs) j.options.validate();
  // Jobs of one step and norm, in index order, cut into groups of the target's lanes.
  std::map<std::pair<double, bool>, std::vector<std::size_t>> by_kind;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    by_kind[{jobs[i].options.step, jobs[i].options.homogeneous_norm}].push_back(i);
  const std::size_t lanes = lanes_target().lanes;
  std::vector<std::vector<std::size_t>> groups;
  for (const auto& [kind, members] : by_kind)
    for (std::size_t first = 0; first < members.size(); first += lanes)
      groups.emplace_back(members.begin() + static_cast<std::ptrdiff_t>(first),
                          members.begin() + static_cast<std::ptrdiff_t>(std::min(first + lanes, members.size())));
  std::vector<ChainRun> out(jobs.size());
  tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
    std::vector<ChainJob> group;
    for (std::size_t i : groups[g]) group.push_back(jobs[i]);
    std::vector<ChainRun> runs(group.size());
    simulate_chain_group(chain, group, runs);
    for (std::size_t m = 0; m < group.size(); ++m) out[groups[g][m]] = runs[m];
  });
  return out;
}

std::array<ChainRun, 2> simulate_nominal_chains(const Study& study) {
  const control::Lemma4Chain chain1(study.gains.k(), study.gains.sub1.l, study.gains.beta(1));
  const control::Lemma4Chain chain2(study.gains.k(), study.gains.sub2.l, study.gains.beta(2));
  ChainRunOptions o;
  o.step = study.simulation.control_period;
  o.horizon = study.simulation.horizon;
  o.tolerance = study.metrics.tolerance;
  o.divergence_limit = study.simulation.divergence_limit;
  const auto z1 = study.initial.sub1();
  const auto z2 = study.initial.sub2();
  return {simulate_chain(chain1, z1, o), simulate_chain(chain2, z2, o)};
}

}  // namespace chaintune::sim
