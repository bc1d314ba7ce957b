#include "chaintune/tune/tuner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "chaintune/control/gains.h"
#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/tune/front.h"
#include "chaintune/tune/population.h"
#include "chaintune/tune/search.h"

namespace chaintune::tune {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A population's keys: a candidate that reached a later race sorts before every one that was
// raced out earlier (objectives stay far below this).
constexpr double kRaceKey = 1e12;
// A population's runs are given up only this far beyond the incumbent's value: the search
// ranks a generation, so candidates a little worse than the incumbent must keep exact values
// (given up at the incumbent's value, they would all tie).
constexpr double kPopulationGiveUp = 1.5;
// NSGA-II's population when [tune] population is 0.
constexpr int kFrontPopulation = 20;
// Share of the adversary's budget for its global phase (random population); the rest polishes
// the best scenario locally.
constexpr double kAdversaryGlobalShare = 2.0 / 3.0;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Search coordinates: log(value) for log-scale gains, the value otherwise.
double to_x(const FreeParameter& p, double value) { return p.log_scale ? std::log(value) : value; }
double from_x(const FreeParameter& p, double x) { return p.log_scale ? std::exp(x) : x; }

// A candidate and its evaluation; feasible beats infeasible, then the lower objective.
struct Incumbent {
  control::Theorem5Gains gains;
  std::vector<double> values;
  Evaluation eval;
  [[nodiscard]] bool beaten_by(const Evaluation& e) const {
    if (!e.complete && e.simulated) return false;  // given up: it cannot beat this
    if (e.feasible() != eval.feasible()) return e.feasible();
    return e.objective < eval.objective;
  }
  // Runs of a candidate may be given up once they pass this (only against a feasible one).
  [[nodiscard]] double give_up_after() const { return eval.feasible() ? eval.value : kInf; }
};

// A search that ended before its budget: the time limit or a stop.
TuneEnd ended(Termination t) { return t == Termination::kTimeLimit ? TuneEnd::kTimeLimit : TuneEnd::kStopped; }

}  // namespace

const char* to_string(TuneEnd end) {
  switch (end) {
    case TuneEnd::kConverged: return "converged";
    case TuneEnd::kRounds: return "rounds";
    case TuneEnd::kTimeLimit: return "time limit";
    case TuneEnd::kStopped: return "stopped";
  }
  return "rounds";
}

AdversarySpace adversary_space(const sim::Study& study, const Options& o, Family family) {
  AdversarySpace space;
  space.family = family;
  space.cls = o.adversary;
  space.center = study.initial;
  space.horizon = study.simulation.horizon;
  space.switches = o.adversary_switches;
  space.components = o.adversary_components;
  return space;
}

AdversaryResult search_adversary(const sim::Study& study, const control::Theorem5Gains& gains,
                                 const Options& o, Family family, const std::string& label,
                                 const SearchOptions& search, const StopRequested& stop,
                                 const std::function<void(double cost)>& on_evaluation) {
  const AdversarySpace space = adversary_space(study, o, family);
  const sim::Study base = simulated_study(study, gains, o);
  AdversaryResult result;
  const SearchObjective g = [&](std::span<const double> theta) {
    // As W's runs are made (in a batch), so that a scenario's cost is the one W will give it.
    const sim::RunSummary run = sim::simulate_as_in_batch(apply(base, space.scenario(theta, label)));
    const double cost = scenario_cost(run, study.simulation.horizon);
    ++result.evaluations;
    if (on_evaluation) on_evaluation(cost);
    return -cost;  // maximise the cost
  };
  SearchOptions adv = search;
  adv.global = GlobalAlgorithm::kCrs2;
  adv.global_evaluations = static_cast<int>(kAdversaryGlobalShare * o.adversary_evaluations);
  adv.local = LocalAlgorithm::kSbplx;
  adv.local_evaluations = o.adversary_evaluations - adv.global_evaluations;
  adv.local_starts = 1;
  const std::vector<double> lo(space.dimension(), 0.0), hi(space.dimension(), 1.0);
  const SearchSummary inner = minimize(g, std::vector<double>(space.dimension(), 0.5), lo, hi, adv, stop);
  result.cost = -inner.best_value;
  result.scenario = space.scenario(inner.best_x, label);
  result.termination = inner.termination;
  return result;
}

control::Theorem5Gains with_values(const control::Theorem5Gains& gains,
                                   const std::vector<FreeParameter>& free,
                                   const std::vector<double>& values) {
  control::Theorem5Gains g = gains;
  for (std::size_t i = 0; i < free.size(); ++i) control::set_gain(g, free[i].name, values[i]);
  return g;
}

void check_free(const FreeParameter& p, std::span<const control::GainParameter> domain) {
  const auto it = std::find_if(domain.begin(), domain.end(),
                               [&p](const control::GainParameter& g) { return g.name == p.name; });
  if (it == domain.end())
    throw InputError({"", 0, "tune.free." + p.name},
                     "a gain of the study (k, sub1.l1, sub2.l3, sub1.b, sub2.a_c, ...; beta only when given explicitly)",
                     "unknown gain '" + p.name + "'");
  const FieldSpec& d = *it->domain;  // the gain's key's list entry
  if (!(p.lo < p.hi) || !d.contains(p.lo) || !d.contains(p.hi))
    throw InputError({"", 0, "tune.free." + p.name}, "bounds [lo, hi] with lo < hi, each " + d.expected_number(),
                     "[" + format_number(p.lo) + ", " + format_number(p.hi) + "]");
}

void validate_problem(const sim::Study& study, const Options& o) {
  // The free gains against the study's domains first: the loader's rule, with its words.
  for (const FreeParameter& p : o.free) check_free(p, control::gain_parameters(study.gains));
  o.validate();
  sim::validate(study);
  if (study.law != control::Law::kTheorem5)
    throw InputError({"", 0, "controller.law"}, "\"theorem5\" (tune searches Theorem 5's gains)",
                     "a baseline law");
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(study.tau_max[i]))
      throw InputError({"", 0, "actuator.tau_max"},
                       "finite torque limits for tune (without one, larger gains are always faster)",
                       format_number(study.tau_max[i]));
  const auto domain = control::gain_parameters(study.gains);
  for (const FreeParameter& p : o.free) {
    check_free(p, domain);
    if (std::count_if(o.free.begin(), o.free.end(), [&p](const FreeParameter& q) { return q.name == p.name; }) > 1)
      throw InputError({"", 0, "tune.free." + p.name}, "each gain once", "twice");
  }
  require_inside(study, o.adversary);
  if (o.objective == Objective::kFront &&
      std::find(o.front_axes.begin(), o.front_axes.end(), FrontAxis::kSampled) != o.front_axes.end() &&
      o.sampled_samples <= 0)
    throw InputError({"", 0, "tune.sampled.samples"}, "sampled scenarios (> 0) for the front's axis \"sampled\"", "0");
  if (o.censored_value > 0.0 && o.censored_value < study.simulation.horizon)
    throw InputError({"", 0, "tune.censored_value"},
                     "a number of seconds >= the horizon (" + format_number(study.simulation.horizon) +
                         " s): an unsettled sample must not cost less than a settled one",
                     format_number(o.censored_value));
}

TuneResult tune(const sim::Study& study, const Options& o, const Callbacks& cb,
                const std::vector<sim::Study>& sampled) {
  validate_problem(study, o);
  for (const sim::Study& s : sampled) sim::validate(s);
  const Clock::time_point t0 = Clock::now();
  TuneResult result;
  result.theorem_constraints = o.theorem_constraints;
  result.start = study.gains;
  for (const FreeParameter& p : o.free) {
    result.names.push_back(p.name);
    result.start_values.push_back(control::get_gain(study.gains, p.name));
  }
  result.w = deterministic_scenarios(study, o.adversary);
  std::vector<Scenario>& w = result.w;

  std::vector<double> lo, hi, x_start;
  for (std::size_t i = 0; i < o.free.size(); ++i) {
    const FreeParameter& p = o.free[i];
    lo.push_back(to_x(p, p.lo));
    hi.push_back(to_x(p, p.hi));
    x_start.push_back(std::clamp(to_x(p, result.start_values[i]), lo.back(), hi.back()));
  }
  auto values_of = [&](std::span<const double> x) {
    std::vector<double> v(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) v[i] = from_x(o.free[i], x[i]);
    return v;
  };
  // A generation's candidates (search coordinates) as gain values and gains.
  const auto candidates = [&](const std::vector<std::vector<double>>& xs) {
    std::pair<std::vector<std::vector<double>>, std::vector<control::Theorem5Gains>> c;
    for (const auto& x : xs) {
      c.first.push_back(values_of(x));
      c.second.push_back(with_values(study.gains, o.free, c.first.back()));
    }
    return c;
  };

  SearchOptions search;
  search.global = o.global;
  search.global_evaluations = o.global_evaluations;
  search.local = o.local;
  search.local_evaluations = o.local_evaluations;
  search.local_starts = o.local_starts;
  search.seed = o.seed;
  if (o.max_time > 0.0)
    search.deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.max_time));
  // The local polish alone, from one point (the population searches' later rounds).
  SearchOptions polish = search;
  polish.global_evaluations = 0;
  polish.local_starts = 1;

  // The evaluations planned: each round's search at its budget and the adversary's two families.
  const bool front_mode = o.objective == Objective::kFront;
  const bool population = o.global == GlobalAlgorithm::kCmaes || front_mode;
  const double planned = [&] {
    const double polished = o.local == LocalAlgorithm::kNone ? 1.0 : o.local_evaluations + 1.0;
    const double first = population ? o.global_evaluations + polished
                                    : o.global_evaluations + 1.0 + o.local_evaluations * std::max(1, o.local_starts);
    const double later = population ? polished : first;
    return 1.0 + first + (o.rounds - 1) * later + o.rounds * (2.0 * o.adversary_evaluations + 1.0);
  }();
  std::string races;  // the population search's races, "32/64/128/256"
  if (population && !front_mode && o.racing && !sampled.empty())
    for (std::size_t n = std::min<std::size_t>(sampled.size(), static_cast<std::size_t>(o.racing_samples));;
         n = std::min(sampled.size(), 2 * n)) {
      races += (races.empty() ? "" : "/") + std::to_string(n);
      if (n == sampled.size()) break;
    }
  int generation = 0;
  std::vector<FrontPoint> archive;  // objective = front: every design judged (gain values, axes)
  auto report = [&](const std::string& stage, int round, const Incumbent& inc) {
    if (!cb.progress) return;
    const double elapsed = seconds_since(t0);
    Progress p{stage, round, result.evaluations, inc.eval.value, inc.eval.feasible(), w.size(), elapsed};
    p.fraction = std::min(1.0, result.evaluations / planned);
    p.rate = elapsed > 0.0 ? result.evaluations / elapsed : 0.0;
    const bool searching = stage.find("search") != std::string::npos;
    p.generation = searching ? generation : 0;
    p.races = searching && generation > 0 ? races : "";
    cb.progress(p);
  };
  auto record = [&](const std::string& phase, int round, std::vector<double> params, const Evaluation& e,
                    const Incumbent& inc) {
    result.history.push_back({result.evaluations, round, phase, std::move(params), e.objective,
                              e.worst_cost, e.feasible(), e.violation(), inc.eval.value, w.size(),
                              seconds_since(t0), e.sampled_value});
  };

  // The start (clamped into the bounds) is the first incumbent.
  Incumbent inc;
  inc.values = values_of(x_start);
  inc.gains = with_values(study.gains, o.free, inc.values);
  inc.eval = evaluate(study, inc.gains, w, o, kInf, sampled);
  ++result.evaluations;
  record("start", 0, inc.values, inc.eval, inc);
  const Evaluation start_eval = inc.eval;  // on the first W, every run to the horizon
  const std::size_t first_w = w.size();
  TuneEnd termination = TuneEnd::kRounds;
  std::string why;

  for (int round = 1; round <= o.rounds; ++round) {
    result.rounds = round;
    // Outer search on the current W.
    const SearchObjective f = [&](std::span<const double> x) {
      const std::vector<double> v = values_of(x);
      const control::Theorem5Gains g = with_values(study.gains, o.free, v);
      // Runs given up at the incumbent's value cost at least that much, so a candidate with one
      // cannot beat it under the worst case; a quantile or CVaR of lower bounds can still fall
      // below it: then its given-up runs are run to the horizon and it is judged exactly.
      const Evaluation e = evaluate(study, g, w, o, inc.give_up_after(), sampled, inc.eval.objective, cb.stop);
      if (cb.stop && cb.stop()) return e.objective;  // cut short by the stop: not a result, not counted
      ++result.evaluations;
      if (inc.beaten_by(e)) inc = {g, v, e};
      record("search", round, v, e, inc);
      report("search", round, inc);
      return e.objective;
    };
    std::vector<double> x0(o.free.size());
    for (std::size_t i = 0; i < x0.size(); ++i) x0[i] = to_x(o.free[i], inc.values[i]);
    SearchSummary outer;
    if (front_mode && round == 1) {
      // The Pareto front: NSGA-II, a generation judged as one batch, every run to the horizon
      // (a run given up would make an axis a lower bound) and not raced (a race ranks by one value).
      Options judge = o;
      judge.racing = false;
      const FrontObjective ff = [&](const std::vector<std::vector<double>>& xs) {
        const auto [values, gains] = candidates(xs);
        const std::vector<Evaluation> es = evaluate_generation(study, gains, w, judge, kInf, sampled, kInf, cb.stop);
        std::vector<FrontPoint> points;
        for (std::size_t k = 0; k < es.size(); ++k) {
          const Evaluation& e = es[k];
          points.push_back({{}, front_axes(e, o), e.feasible() ? 0.0 : e.violation()});
          if (cb.stop && cb.stop()) continue;  // cut short by the stop: not a result
          ++result.evaluations;
          if (inc.beaten_by(e)) inc = {gains[k], values[k], e};
          archive.push_back({values[k], points.back().axes, points.back().violation});  // x: gain values
          record("search", round, values[k], e, inc);
        }
        report("front search", round, inc);
        return points;
      };
      std::vector<std::vector<double>> seeds = {x0};
      for (const auto& v : o.front_include_values) {
        std::vector<double> x(v.size());
        for (std::size_t i = 0; i < v.size(); ++i)
          x[i] = o.free[i].log_scale && !(v[i] > 0.0) ? lo[i] : to_x(o.free[i], v[i]);  // front_search clamps
        seeds.push_back(x);
      }
      FrontOptions fo;
      fo.evaluations = o.global_evaluations;
      fo.population = o.population > 0 ? o.population : kFrontPopulation;
      fo.seed = o.seed;
      fo.deadline = search.deadline;
      const FrontResult fr = front_search(ff, seeds, lo, hi, fo, cb.stop, [&](int g, int) { generation = g; });
      outer.termination = fr.termination;
    } else if (o.global == GlobalAlgorithm::kCmaes && o.global_evaluations > 0 && round == 1) {
      // The population search: a generation at a time, its candidates judged together (and
      // raced); its keys order them by the race they reached, then by objective.
      const BatchObjective fb = [&](const std::vector<std::vector<double>>& xs) {
        const auto [values, gains] = candidates(xs);
        const std::vector<Evaluation> es =
            evaluate_generation(study, gains, w, o, kPopulationGiveUp * inc.give_up_after(), sampled, inc.eval.objective, cb.stop);
        std::vector<double> keys(es.size());
        int last_race = 0;
        for (const Evaluation& e : es) last_race = std::max(last_race, e.race);
        ++generation;
        for (std::size_t k = 0; k < es.size(); ++k) {
          const Evaluation& e = es[k];
          keys[k] = kRaceKey * (last_race - e.race) + e.objective;
          if (cb.stop && cb.stop()) continue;  // cut short by the stop: not a result, not counted
          ++result.evaluations;
          if (!e.raced_out && inc.beaten_by(e)) inc = {gains[k], values[k], e};
          record("search", round, values[k], e, inc);
        }
        report("search", round, inc);
        return keys;
      };
      PopulationOptions po;
      po.evaluations = o.global_evaluations;
      po.population = o.population;
      po.seed = o.seed;
      po.deadline = search.deadline;
      outer = population_search(fb, x0, lo, hi, po, cb.stop);
      if (outer.termination == Termination::kBudget && o.local != LocalAlgorithm::kNone) {
        // The polish from the incumbent, one candidate at a time.
        for (std::size_t i = 0; i < x0.size(); ++i) x0[i] = to_x(o.free[i], inc.values[i]);
        outer = minimize(f, x0, lo, hi, polish, cb.stop);
      }
    } else if (o.global == GlobalAlgorithm::kCmaes || front_mode) {
      // Later rounds (W has grown): the polish from the incumbent.
      outer = minimize(f, x0, lo, hi, polish, cb.stop);
    } else {
      outer = minimize(f, x0, lo, hi, search, cb.stop);
    }
    if (outer.termination != Termination::kBudget) {
      termination = ended(outer.termination);
      break;
    }
    // Inner search: a worse scenario for the incumbent, inside the class.
    double worst_found = -kInf;
    Scenario worst_scenario;
    bool stopped = false;
    for (Family family : {Family::kSlopeLimited, Family::kMultisine}) {
      const std::string label = "adversary " + std::to_string(round) + " (" + to_string(family) + ")";
      const AdversaryResult a = search_adversary(
          study, inc.gains, o, family, label, search, cb.stop, [&](double cost) {
            ++result.evaluations;
            Evaluation e;
            e.objective = e.worst_cost = cost;
            record(std::string("adversary ") + to_string(family), round, {}, e, inc);
            report("adversary", round, inc);
          });
      if (a.cost > worst_found) {
        worst_found = a.cost;
        worst_scenario = a.scenario;
      }
      if (a.termination != Termination::kBudget) {
        termination = ended(a.termination);
        stopped = true;
        break;
      }
    }
    if (stopped) break;
    const double gain = worst_found - inc.eval.worst_cost;
    result.adversary_gain.push_back(gain);
    if (gain <= o.adversary_tolerance) {
      termination = TuneEnd::kConverged;
      char text[160];
      if (gain > 0.0) {
        std::snprintf(text, sizeof text, "the adversary raised the worst case by %.3f s, within %g s", gain,
                      o.adversary_tolerance);
      } else {
        std::snprintf(text, sizeof text,
                      "the adversary found no scenario worse than W's worst (its worst was %.3f s below)", -gain);
      }
      why = text;
      break;
    }
    w.push_back(worst_scenario);
    inc.eval = evaluate(study, inc.gains, w, o, kInf, sampled);  // the incumbent on the grown W
    ++result.evaluations;
    record("search", round, inc.values, inc.eval, inc);
  }

  // The front: the archive's non-dominated feasible designs, judged again on the final W (it may
  // have grown), and those of them that stay non-dominated, by the first axis.
  if (front_mode && !archive.empty()) {
    std::vector<FrontPoint> feasible;
    for (const FrontPoint& p : archive)
      if (p.violation <= 0.0) feasible.push_back(p);
    std::vector<FrontPoint> first = non_dominated(feasible);
    std::vector<control::Theorem5Gains> gains;
    for (const FrontPoint& p : first) gains.push_back(with_values(study.gains, o.free, p.x));
    Options judge = o;
    judge.racing = false;
    const std::vector<Evaluation> es = evaluate_generation(study, gains, w, judge, kInf, sampled, kInf);
    std::vector<FrontPoint> again;
    for (std::size_t k = 0; k < es.size(); ++k) {
      again.push_back({first[k].x, front_axes(es[k], o), es[k].feasible() ? 0.0 : es[k].violation()});
      result.front.push_back({first[k].x, gains[k], again.back().axes, es[k]});
    }
    std::vector<FrontEntry> kept;
    for (std::size_t k = 0; k < again.size(); ++k) {
      bool beaten = again[k].violation > 0.0;
      for (std::size_t j = 0; j < again.size() && !beaten; ++j)
        beaten = j != k && (dominates(again[j], again[k]) || (j < k && again[j].axes == again[k].axes));  // once each
      if (!beaten) kept.push_back(std::move(result.front[k]));
    }
    std::stable_sort(kept.begin(), kept.end(), [](const FrontEntry& a, const FrontEntry& b) { return a.axes[0] < b.axes[0]; });
    result.front = std::move(kept);
  }
  // Both designs on the final W, every run to the horizon.
  result.best = inc.gains;
  result.best_values = inc.values;
  // After a stop, evaluations already made on the final W to the horizon stand (a stop must
  // end the command within about a second, not after two more passes over W): the incumbent's
  // is always on the current W; the start's only while W has not grown.
  const bool stopped = termination == TuneEnd::kStopped;
  result.best_eval = stopped && inc.eval.complete ? inc.eval : evaluate(study, inc.gains, w, o, kInf, sampled);
  result.start_eval =
      stopped && w.size() == first_w ? start_eval : evaluate(study, study.gains, w, o, kInf, sampled);
  result.sampled = sampled.size();
  result.horizon = study.simulation.horizon;
  result.lower_bound = subsystem1_lower_bound(study, w, o.adversary);
  result.termination = termination;
  result.wall_time = seconds_since(t0);
  result.message = why.empty() ? std::string("search ended: ") + to_string(termination) : why;
  if (!result.best_eval.feasible()) result.message += "; no candidate met every constraint";
  return result;
}

WorstSettling worst_settling(const Evaluation& e) {
  if (e.runs.empty()) return {};
  std::array<std::optional<double>, 3> worst{0.0, 0.0, 0.0};  // overall, 1, 2
  for (const sim::RunSummary& r : e.runs) {
    const std::array<std::optional<double>, 3> t = {r.overall_settling_time, r.sub[0].settling_time,
                                                    r.sub[1].settling_time};
    for (std::size_t i = 0; i < 3; ++i)
      worst[i] = worst[i] && t[i] ? std::optional<double>(std::max(*worst[i], *t[i])) : std::nullopt;
  }
  return {worst[0], worst[1], worst[2]};
}

std::optional<double> claimed_settling_time(const Evaluation& e, double horizon) {
  std::optional<double> claimed = worst_settling(e).overall;
  if (std::isfinite(e.sampled_value))
    claimed = claimed && e.sampled_value <= horizon ? std::optional<double>(std::max(*claimed, e.sampled_value))
                                                    : std::nullopt;
  return claimed;
}

}  // namespace chaintune::tune
