#include "chaintune/core/threads.h"
#include "chaintune/tune/options.h"

#include <cmath>

#include "chaintune/core/error.h"

namespace chaintune::tune {

namespace {
void require(bool ok, const std::string& key, const std::string& expected, const std::string& got) {
  if (!ok) throw InputError({"", 0, key}, expected, got);
}
}  // namespace

void Options::validate() const {
  require(!free.empty(), "tune.free", "at least one free gain (e.g. sub2.l1 = [0.1, 10])", "none");
  for (const FreeParameter& p : free) {
    std::string key = "tune.free.";
    key.append(p.name);
    std::string expected = "bounds [lo, hi] with lo < hi";
    if (p.log_scale) expected.append(" and lo > 0");
    std::string got = "[";
    got.append(format_number(p.lo)).append(", ").append(format_number(p.hi)).append("]");
    require(std::isfinite(p.lo) && std::isfinite(p.hi) && p.lo < p.hi && (!p.log_scale || p.lo > 0.0),
            key, expected, got);
  }
  for (int i = 0; i < 2; ++i) {
    require(adversary.bound[i] >= 0.0 && std::isfinite(adversary.bound[i]), "tune.adversary.bound",
            "finite numbers >= 0", format_number(adversary.bound[i]));
    require(adversary.rate[i] >= 0.0 && std::isfinite(adversary.rate[i]), "tune.adversary.rate",
            "finite numbers >= 0", format_number(adversary.rate[i]));
  }
  for (double h : adversary.initial_half_width)
    require(h >= 0.0 && std::isfinite(h), "tune.adversary.initial_half_width", "finite numbers >= 0",
            format_number(h));
  require(tie_break_weight >= 0.0 && std::isfinite(tie_break_weight), "tune.tie_break_weight",
          "a finite number >= 0", format_number(tie_break_weight));
  require(max_saturated_fraction >= 0.0 && max_saturated_fraction <= 1.0,
          "tune.max_saturated_fraction", "a number in [0, 1]", format_number(max_saturated_fraction));
  require(max_torque_variation_rate > 0.0, "tune.max_torque_variation_rate", "a number > 0 (or inf)",
          format_number(max_torque_variation_rate));
  require(global_evaluations >= 0, "tune.global_evaluations", "an integer >= 0",
          std::to_string(global_evaluations));
  require(local_evaluations >= 0, "tune.local_evaluations", "an integer >= 0",
          std::to_string(local_evaluations));
  require(local_starts >= 1 && local_starts <= 100, "tune.local_starts", "an integer in [1, 100]",
          std::to_string(local_starts));
  require(rounds >= 1, "tune.rounds", "an integer >= 1", std::to_string(rounds));
  require(adversary_evaluations >= 0, "tune.adversary_evaluations", "an integer >= 0",
          std::to_string(adversary_evaluations));
  require(adversary_tolerance >= 0.0, "tune.adversary_tolerance", "a number >= 0",
          format_number(adversary_tolerance));
  require(adversary_switches >= 1 && adversary_switches <= 64, "tune.adversary_switches",
          "an integer in [1, 64]", std::to_string(adversary_switches));
  require(adversary_components >= 1 && adversary_components <= 16, "tune.adversary_components",
          "an integer in [1, 16]", std::to_string(adversary_components));
  require(threads_in_range(threads), "--threads", kThreadsExpected, std::to_string(threads));
  require(certificate_samples >= 0 && certificate_samples <= 100000000, "tune.certificate_samples",
          "an integer in [0, 1e8]", std::to_string(certificate_samples));
  require(certificate_confidence > 0.0 && certificate_confidence < 1.0, "tune.certificate_confidence",
          "a number in (0, 1)", format_number(certificate_confidence));
  require(sampled_samples >= 0 && sampled_samples <= 1000000, "tune.sampled.samples", "an integer in [0, 1e6]",
          std::to_string(sampled_samples));
  require(risk_level >= 0.0 && risk_level < 1.0, "tune.risk_level", "a number in [0, 1)", format_number(risk_level));
  require(censored_value >= 0.0 && std::isfinite(censored_value), "tune.censored_value",
          "a finite number of seconds >= the horizon (0 = twice the horizon)", format_number(censored_value));
  require(max_time >= 0.0, "--max-time", "a number of seconds >= 0 (0 = no limit)", format_number(max_time));
}

const char* to_string(GlobalAlgorithm a) {
  switch (a) {
    case GlobalAlgorithm::kDirectL: return "direct_l";
    case GlobalAlgorithm::kCrs2: return "crs2";
    case GlobalAlgorithm::kIsres: return "isres";
    case GlobalAlgorithm::kEsch: return "esch";
    case GlobalAlgorithm::kMlsl: return "mlsl";
  }
  return "direct_l";
}

const char* to_string(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::kNone: return "none";
    case LocalAlgorithm::kSbplx: return "sbplx";
    case LocalAlgorithm::kNelderMead: return "neldermead";
    case LocalAlgorithm::kBobyqa: return "bobyqa";
    case LocalAlgorithm::kCobyla: return "cobyla";
  }
  return "none";
}

const char* to_string(TieBreak t) { return t == TieBreak::kItae ? "itae" : "energy"; }
const char* to_string(Effort e) { return e == Effort::kPeak ? "peak" : "saturate"; }
const char* to_string(Objective o) {
  switch (o) {
    case Objective::kWorst: return "worst";
    case Objective::kQuantile: return "quantile";
    case Objective::kCvar: return "cvar";
  }
  return "worst";
}

}  // namespace chaintune::tune
