#include "chaintune/montecarlo/summary.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "chaintune/sim/lanes.h"

namespace chaintune::montecarlo {

namespace {
// The a posteriori checks of Theorem 5 each sample records (their ids in verify.json).
const char* const kChecks[] = {"theorem5.a_b_aposteriori", "theorem5.reaching_time", "theorem5.reaching_rate"};
}  // namespace

std::vector<std::size_t> worst_samples(const std::vector<SampleRecord>& records, std::size_t count) {
  std::vector<std::size_t> order(records.size());
  std::iota(order.begin(), order.end(), 0);
  auto badness = [&](std::size_t j) {
    const SampleRecord& r = records[j];
    if (r.diverged) return std::pair{2, 0.0};
    if (!r.settling) return std::pair{1, r.residual_band};  // the farthest from settling first
    return std::pair{0, *r.settling};
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return badness(a) > badness(b); });
  order.resize(std::min(count, order.size()));
  return order;
}

Summary summarize(const std::vector<SampleRecord>& records, const Options& o, const std::string& study_path) {
  Summary s;
  s.study = study_path;
  s.samples = static_cast<long>(records.size());
  s.seed = o.seed;
  s.lanes_target = sim::lanes_label();
  s.varied = o.vary;
  const auto quantiles = [&](std::optional<double> SampleRecord::*field) {
    std::vector<double> v;
    for (const auto& r : records) v.push_back((r.*field).value_or(INFINITY));
    SettlingQuantiles q;
    for (std::size_t i = 0; i < 3; ++i) q.at[i] = quantile(v, kSettlingLevels[i]);
    const double mx = v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    if (std::isfinite(mx)) q.max = mx;
    return q;
  };
  s.subsystem1 = quantiles(&SampleRecord::settling1);
  s.subsystem2 = quantiles(&SampleRecord::settling2);
  s.overall = quantiles(&SampleRecord::settling);
  const long n = s.samples;
  const auto count = [&](auto pred) { return static_cast<long>(std::count_if(records.begin(), records.end(), pred)); };
  if (n > 0) {
    s.failure["not_settled"] = clopper_pearson(count([](const SampleRecord& r) { return !r.settling && !r.diverged; }), n);
    // Its two reasons (the dwell rule): a subsystem outside the band at the horizon, or none
    // outside but one that entered too late to confirm.
    s.failure["not_settled: outside band at the horizon"] =
        clopper_pearson(count([](const SampleRecord& r) { return r.outside_at_horizon(); }), n);
    s.failure["not_settled: entered too late to confirm"] =
        clopper_pearson(count([](const SampleRecord& r) { return r.entered_too_late(); }), n);
    s.failure["diverged"] = clopper_pearson(count([](const SampleRecord& r) { return r.diverged; }), n);
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string sub = " (subsystem " + std::to_string(i + 1) + ")";
      s.failure[std::string(kChecks[0]).append(sub)] = clopper_pearson(count([i](const SampleRecord& r) { return !r.a_b_aposteriori_holds[i]; }), n);
      s.failure[std::string(kChecks[1]).append(sub)] =
          clopper_pearson(count([i](const SampleRecord& r) { return !r.reaching_time_holds[i]; }), n);
      s.failure[std::string(kChecks[2]).append(sub)] =
          clopper_pearson(count([i](const SampleRecord& r) { return !r.reaching_rate_holds[i]; }), n);
    }
  }
  s.confidence = 0.95;
  s.disturbance_bound = o.disturbance_bound;
  s.disturbance_rate = o.disturbance_rate;
  s.exceed_bounds = o.exceed_bounds;
  s.samples_outside = count([](const SampleRecord& r) { return r.outside_bounds; });
  int k = 1;
  for (std::size_t idx : worst_samples(records, static_cast<std::size_t>(o.worst))) {
    const SampleRecord& r = records[idx];
    s.worst.push_back({r.index, sim::run_status(r.settling.has_value(), r.diverged), r.settling,
                       "worst/" + std::to_string(k++) + ".toml"});
  }
  return s;
}

}  // namespace chaintune::montecarlo
