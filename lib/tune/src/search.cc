#include "chaintune/tune/search.h"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>

#include "chaintune/core/error.h"

namespace chaintune::tune {

namespace {

// Local starts closer than this (in the largest coordinate, as a fraction of the box) to an
// earlier one are skipped: they would polish into the same basin.
constexpr double kLocalStartSeparation = 0.1;

nlopt::algorithm nlopt_global(GlobalAlgorithm a) {
  switch (a) {
    case GlobalAlgorithm::kDirectL: return nlopt::GN_DIRECT_L;
    case GlobalAlgorithm::kCrs2: return nlopt::GN_CRS2_LM;
    case GlobalAlgorithm::kIsres: return nlopt::GN_ISRES;
    case GlobalAlgorithm::kEsch: return nlopt::GN_ESCH;
    case GlobalAlgorithm::kMlsl: return nlopt::G_MLSL_LDS;
    case GlobalAlgorithm::kCmaes: break;  // not NLopt's: population.h (the tuner never asks here)
  }
  return nlopt::GN_DIRECT_L;
}

nlopt::algorithm nlopt_local(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::kSbplx: return nlopt::LN_SBPLX;
    case LocalAlgorithm::kNelderMead: return nlopt::LN_NELDERMEAD;
    case LocalAlgorithm::kBobyqa: return nlopt::LN_BOBYQA;
    case LocalAlgorithm::kCobyla: return nlopt::LN_COBYLA;
    case LocalAlgorithm::kNone: break;
  }
  return nlopt::LN_SBPLX;
}

// State shared with NLopt's C callback for one phase.
struct Phase {
  const SearchObjective* f;
  const StopRequested* stop;
  const SearchOptions* options;
  SearchSummary* summary;
  std::vector<std::pair<double, std::vector<double>>>* seen;  // (value, x) of the global phase
  nlopt::opt* opt;
  std::exception_ptr error;  // the objective's exception, rethrown after optimize()
  std::optional<Termination> ended;
};

double trampoline(unsigned n, const double* x, double* /*grad*/, void* data) {
  auto* p = static_cast<Phase*>(data);
  try {
    if (p->stop && *p->stop && (*p->stop)()) {
      p->ended = Termination::kStopped;
      p->opt->force_stop();
      return HUGE_VAL;
    }
    if (p->options->deadline && Clock::now() >= *p->options->deadline) {
      p->ended = Termination::kTimeLimit;
      p->opt->force_stop();
      return HUGE_VAL;
    }
    const double v = (*p->f)(std::span<const double>(x, n));
    ++p->summary->evaluations;
    if (p->seen != nullptr) p->seen->emplace_back(v, std::vector<double>(x, x + n));
    if (v < p->summary->best_value) {
      p->summary->best_value = v;
      p->summary->best_x.assign(x, x + n);
    }
    return std::isfinite(v) ? v : HUGE_VAL;
  } catch (...) {
    // Nothing may escape through NLopt's C frames: keep it, stop, rethrow after optimize().
    p->error = std::current_exception();
    p->opt->force_stop();
    return HUGE_VAL;
  }
}

std::string describe(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation budget used";
    case nlopt::MAXTIME_REACHED: return "time limit";
    case nlopt::FORCED_STOP: return "stopped";
    default: return "nlopt result " + std::to_string(static_cast<int>(r));
  }
}

// Runs one phase; returns false when the search must end (stop, deadline).
bool run_phase(nlopt::algorithm algorithm, int budget, const std::vector<double>& lo,
               const std::vector<double>& hi, std::vector<double> x, Phase& phase,
               const char* name) {
  if (budget <= 0) return true;
  nlopt::opt opt(algorithm, static_cast<unsigned>(lo.size()));
  if (algorithm == nlopt::G_MLSL_LDS) {
    // Its local searches: the local algorithm with the per-start budget, stopping on the same
    // relative step as a local phase.
    nlopt::opt local(nlopt_local(phase.options->local == LocalAlgorithm::kNone ? LocalAlgorithm::kSbplx
                                                                               : phase.options->local),
                     static_cast<unsigned>(lo.size()));
    local.set_maxeval(std::max(1, phase.options->local_evaluations));
    std::vector<double> step(lo.size());
    for (std::size_t i = 0; i < lo.size(); ++i) step[i] = 1e-4 * (hi[i] - lo[i]);
    local.set_xtol_abs(step);
    opt.set_local_optimizer(local);
  }
  phase.opt = &opt;
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(trampoline, &phase);
  opt.set_maxeval(budget);
  // Local phases stop on a relative step of 1e-4 of the box (tighter is below what a
  // settling time sampled at the control period can tell apart).
  std::vector<double> dx(lo.size());
  for (std::size_t i = 0; i < lo.size(); ++i) dx[i] = 1e-4 * (hi[i] - lo[i]);
  opt.set_xtol_abs(dx);
  if (phase.options->deadline) {
    const double left = std::chrono::duration<double>(*phase.options->deadline - Clock::now()).count();
    if (left <= 0.0) {
      phase.ended = Termination::kTimeLimit;
      return false;
    }
    opt.set_maxtime(left);
  }
  double value = 0.0;
  nlopt::result r = nlopt::FAILURE;
  try {
    r = opt.optimize(x, value);
  } catch (const nlopt::forced_stop&) {
    r = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  }
  if (phase.error) std::rethrow_exception(phase.error);
  if (r == nlopt::MAXTIME_REACHED) phase.ended = Termination::kTimeLimit;
  auto& msg = phase.summary->message;
  msg += std::string(msg.empty() ? "" : "; ") + name + ": " + describe(r);
  return !phase.ended.has_value();
}

}  // namespace

const char* to_string(Termination t) {
  switch (t) {
    case Termination::kBudget: return "budget";
    case Termination::kTimeLimit: return "time limit";
    case Termination::kStopped: return "stopped";
  }
  return "budget";
}

SearchSummary minimize(const SearchObjective& f, std::vector<double> x0, const std::vector<double>& lo,
                       const std::vector<double>& hi, const SearchOptions& options,
                       const StopRequested& stop) {
  if (x0.size() != lo.size() || lo.size() != hi.size() || lo.empty())
    throw InputError({"", 0, "tune.free"}, "start and bounds of one length >= 1",
                     std::to_string(x0.size()) + ", " + std::to_string(lo.size()) + ", " +
                         std::to_string(hi.size()));
  for (std::size_t i = 0; i < x0.size(); ++i) x0[i] = std::clamp(x0[i], lo[i], hi[i]);
  nlopt::srand(options.seed);  // the random algorithms' stream: same seed, same search
  SearchSummary summary;
  summary.best_x = x0;
  summary.best_value = HUGE_VAL;
  std::vector<std::pair<double, std::vector<double>>> seen;
  Phase phase{&f, &stop, &options, &summary, &seen, nullptr, nullptr, std::nullopt};

  // The start first: the result is never worse than it.
  if (stop && stop()) {
    summary.termination = Termination::kStopped;
    return summary;
  }
  summary.best_value = f(x0);
  ++summary.evaluations;
  seen.emplace_back(summary.best_value, x0);
  bool go_on = run_phase(nlopt_global(options.global), options.global_evaluations, lo, hi, x0,
                         phase, "global");
  phase.seen = nullptr;
  if (go_on && options.local != LocalAlgorithm::kNone) {
    // Local starts: the best points of the global phase, pairwise a tenth of the box apart.
    std::stable_sort(seen.begin(), seen.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::vector<double>> starts;
    for (const auto& [value, x] : seen) {
      if (static_cast<int>(starts.size()) >= std::max(1, options.local_starts)) break;
      const bool apart = std::all_of(starts.begin(), starts.end(), [&](const std::vector<double>& y) {
        double d = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) d = std::max(d, std::fabs(x[i] - y[i]) / (hi[i] - lo[i]));
        return d >= kLocalStartSeparation;
      });
      if (apart) starts.push_back(x);
    }
    for (const auto& x : starts) {
      go_on = run_phase(nlopt_local(options.local), options.local_evaluations, lo, hi, x, phase, "local");
      if (!go_on) break;
    }
  }
  summary.termination = phase.ended.value_or(Termination::kBudget);
  return summary;
}

}  // namespace chaintune::tune
