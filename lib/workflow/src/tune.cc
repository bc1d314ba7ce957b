// chaintune tune as a library call: the min-max search, its outputs, and the certificate of
// the tuned gains on fresh samples of the study's [montecarlo] class.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <type_traits>
#include <optional>
#include <cstdio>
#include <string>

#include "chaintune/core/error.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/montecarlo/statistics.h"
#include "chaintune/sim/batch.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/tune_report.h"
#include "chaintune/tune/tuner.h"
#include "chaintune/verify/verifier.h"
#include "chaintune/workflow/sampled.h"
#include "chaintune/workflow/figure.h"
#include "chaintune/workflow/command_figures.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {

namespace {

// The certificate's samples come from a stream of their own: the study's [montecarlo] seed
// mixed with this constant ("certify!") and the tune seed, so no Monte Carlo of the same study
// (which uses montecarlo.seed) draws them.
constexpr std::uint64_t kCertificateStream = 0x6365727469667921ULL;

// The certificate on fresh samples: M samples of the study's [montecarlo] class with the tuned
// gains; a violation is a sample that does not settle (the dwell rule) by the claimed time T*,
// the tuned worst case over W. The one-sided Clopper-Pearson bound of P(settling > T*) at the
// stated confidence. Null with the reason when there is nothing to certify against.
// The starting and the tuned gains on scenario j, every 10th sample, on the engine the tuner
// ran, with the infinity norms of each subsystem's error (NaN where a coordinate is: a
// diverged run shows as one).
std::vector<io::WorstRunRow> worst_runs(const tune::TuneResult& r, const sim::Study& study, const tune::Options& o,
                                        std::size_t j) {
  std::array<sim::TrajectoryLog, 2> logs;
  const std::array<const control::Theorem5Gains*, 2> gains = {&r.start, &r.best};
  for (std::size_t i = 0; i < 2; ++i) {
    sim::Study s = tune::apply(tune::simulated_study(study, *gains[i], o), r.w[j]);
    s.simulation.log_decimation = 10;
    s.simulation.engine = sim::batch_engine(s);  // as the tuner ran it
    (void)sim::simulate(s, &logs[i]);
  }
  const auto norms = [](const model::ErrorState& z) {
    return std::array<double, 2>{std::max(std::fabs(z.e1), std::fabs(z.ut1)),
                                 std::max({std::fabs(z.e2), std::fabs(z.xt3), std::fabs(z.ut2)})};
  };
  std::vector<io::WorstRunRow> rows(std::min(logs[0].rows.size(), logs[1].rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const sim::TrajectoryRow &a = logs[0].rows[k], &b = logs[1].rows[k];
    rows[k] = {.t = a.t, .start_norm = norms(a.z), .tuned_norm = norms(b.z), .d1 = b.d1, .d2 = b.d2,
               .start_tau = {a.tau1, a.tau2}, .tuned_tau = {b.tau1, b.tau2}};
  }
  return rows;
}

tune::Certificate certificate(const TuneOptions& o, const Hooks& hooks, const io::StudyTemplate& base,
                              const tune::Options& options, const tune::TuneResult& r) {
  const io::StudyFile& file = base.nominal();
  tune::Certificate c;
  if (!file.montecarlo) {
    c.none = "the study has no [montecarlo] section: no class to certify against";
    return c;
  }
  if (hooks.stopped()) {
    c.none = "interrupted before the certificate's samples were run";
    return c;
  }
  if (options.certificate_samples == 0) {
    c.none = "tune.certificate_samples = 0";
    return c;
  }
  const std::optional<double> claimed = tune::claimed_settling_time(r.best_eval, file.study.simulation.horizon);
  montecarlo::Options mc = *file.montecarlo;
  mc.samples = options.certificate_samples;
  mc.seed = mc.seed ^ kCertificateStream ^ (static_cast<std::uint64_t>(options.seed) << 20);
  mc.threads = options.threads;
  const auto make = [&](long index, const std::vector<double>& drawn) {
    sim::Study s = sample_study(base, mc, index, drawn, kMonteCarloVary).study;
    s.gains = r.best;
    return s;
  };
  long violations = 0;
  const double t_star = claimed.value_or(INFINITY);
  montecarlo::Callbacks cb;
  cb.stop = [&hooks] { return hooks.stopped(); };
  const long n = montecarlo::run(mc, 0, 0, make,
                                 [&](const std::vector<montecarlo::SampleRecord>& chunk) {
                                   for (const auto& rec : chunk)
                                     if (!rec.settling || *rec.settling > t_star) ++violations;
                                 },
                                 cb);
  if (n < mc.samples) {  // Ctrl-C: the tuned gains are written, uncertified
    c.none = "interrupted before the certificate's samples were run";
    return c;
  }
  c.samples = n;
  c.violations = violations;
  c.claimed_settling_time = claimed;
  c.confidence = options.certificate_confidence;
  c.bound = montecarlo::clopper_pearson_upper(violations, n, options.certificate_confidence);
  c.seed = mc.seed;
  c.sample_class = "the [montecarlo] section of " + o.common.study;
  return c;
}

// A batch spread over the ranks: rank r makes the r-th contiguous share of the runs (neighbours
// share lane groups, as in one process), and every rank gathers every share in rank order.
// A run's summary does not depend on which runs share its batch, so the whole is the one
// process's batch bit for bit.
std::vector<sim::RunSummary> across_ranks(const Gatherer& world, std::span<const sim::Study> studies,
                                          const sim::BatchOptions& batch) {
  static_assert(std::is_trivially_copyable_v<sim::RunSummary>, "sent between ranks as bytes");
  const auto size = static_cast<std::size_t>(world.size()), rank = static_cast<std::size_t>(world.rank());
  const std::size_t n = studies.size(), from = n * rank / size, to = n * (rank + 1) / size;
  const std::vector<sim::RunSummary> mine = sim::simulate_batch(studies.subspan(from, to - from), batch);
  std::string bytes(mine.size() * sizeof(sim::RunSummary), '\0');
  if (!mine.empty()) std::memcpy(bytes.data(), mine.data(), bytes.size());
  std::vector<sim::RunSummary> all;
  all.reserve(n);
  for (const std::string& part : world.all_gather(bytes)) {
    const std::size_t count = part.size() / sizeof(sim::RunSummary);
    const std::size_t at = all.size();
    all.resize(at + count);
    if (count > 0) std::memcpy(static_cast<void*>(all.data() + at), part.data(), count * sizeof(sim::RunSummary));
  }
  if (all.size() != n) throw std::runtime_error("tune across ranks: a rank's share of a batch went missing");
  return all;
}

// The front (objective = front): each design's axes, value, verify verdict and gains, as
// front.csv and tune.json's "front"; verify runs on each with the study's [verify].
// The front's designs (objective = front), each with its verify verdict under the study's [verify].
std::vector<io::TuneFrontRow> front_rows(const tune::TuneResult& r, const io::StudyFile& file,
                                         const tune::Options& options, const Hooks& hooks) {
  std::vector<io::TuneFrontRow> rows;
  for (std::size_t k = 0; k < r.front.size(); ++k) {
    if (hooks.stopped()) throw Interrupted();
    const tune::FrontEntry& e = r.front[k];
    sim::Study s = file.study;
    s.gains = e.gains;
    const verify::Verification v = verify::verify(s, file.verify, {}, [&hooks] { return hooks.stopped(); });
    io::TuneFrontRow row;
    row.point = k + 1;
    for (std::size_t a = 0; a < e.axes.size(); ++a) row.axes[tune::to_string(options.front_axes[a])] = e.axes[a];
    row.value = e.eval.value;
    row.passed_verify = v.report.passed();
    for (std::size_t i = 0; i < r.names.size(); ++i) row.gains[r.names[i]] = e.values[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

TuneOutcome tune(const TuneOptions& o, const Hooks& hooks, const Gatherer& world) {
  const io::StudyTemplate base = request_template(o.common);
  const io::StudyFile& file = base.nominal();
  if (!file.tune)
    throw InputError({o.common.study, 0, "tune"}, "a [tune] section (see docs/study-file.md)", "none");
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(file.study.tau_max[i]))
      throw InputError({o.common.study, 0, "actuator.tau_max"},
                       "finite torque limits for tune (without one, larger gains are always faster)",
                       format_number(file.study.tau_max[i]));
  tune::Options options = *file.tune;
  if (o.seed) options.seed = *o.seed;
  if (o.threads) options.threads = *o.threads;
  if (o.max_time) options.max_time = *o.max_time;
  const bool ranks = world.size() > 1, root = world.rank() == 0;
  if (ranks && options.max_time > 0.0)
    throw InputError({"--max-time", 0, "--max-time"},
                     "no time limit under mpirun (the ranks could reach it at different points; the budgets bound the "
                     "search)",
                     format_number(options.max_time));
  if (ranks) options.run_batch = [&world](std::span<const sim::Study> s, const sim::BatchOptions& b) {
    return across_ranks(world, s, b);
  };
  // Everything the tuner will refuse is refused here, before anything is written.
  try {
    tune::validate_problem(file.study, options);
  } catch (const InputError& e) {
    throw e.located(o.common.study);
  }
  const bool write = !o.common.out.empty() && root;
  std::optional<io::FolderLock> lock;  // one run at a time on a folder
  if (write) lock.emplace(o.common.out);
  if (write) io::OutputSet::check(o.common.out, o.common.force, input_files(o.common, file.study));
  // Where the study's period or noise leaves its tolerance out of reach for the start gains,
  // say so in one line: the search then has to find gains whose band is smaller, not faster.
  if (file.study.simulation.mode == sim::Mode::kSampled && root) {
    const verify::BandScaling scaling = verify::band_scaling(file.study, [&hooks] { return hooks.stopped(); });
    if (hooks.stopped()) throw Interrupted();
    if (const auto why = verify::tolerance_unreachable(file.study, scaling))
      hooks.note("tune: for the start gains, " + *why);
  }

  Progress line(hooks, "tune", o.common.quiet || !root);
  tune::Callbacks callbacks;  // a stop ends the search; the best point so far is written
  if (!ranks) callbacks.stop = [&hooks] { return hooks.stopped(); };
  callbacks.progress = [&line, &options](const tune::Progress& p) {
    char what[300];
    const std::string generation =
        p.generation > 0 ? ", generation " + std::to_string(p.generation) +
                               (p.races.empty() ? "" : " (raced on " + p.races + " sampled)")
                         : "";
    std::snprintf(what, sizeof what, "round %d %s%s, %d evaluations (%.1f/s), best value %.3f s%s, |W| = %zu",
                  p.round, p.stage.c_str(), generation.c_str(), p.evaluations, p.rate, p.best_worst_cost,
                  p.best_feasible ? "" : " (infeasible)", p.w_size);
    // The share of the planned evaluations, or of the time limit when that is further along.
    const double by_time = options.max_time > 0.0 ? std::min(1.0, p.elapsed / options.max_time) : 0.0;
    line.update(what, std::max(p.fraction, by_time));
  };
  // The sampled scenarios, drawn once (the first is checked before anything is written).
  const std::vector<sim::Study> sampled =
      sampled_studies(base, options, [&line, &hooks, ranks](long done, long total) {
        line.update("drawing the sampled scenarios: " + std::to_string(done) + " of " + std::to_string(total),
                    0.0);
        return ranks || !hooks.stopped();
      });
  if (!ranks && hooks.stopped()) throw Interrupted();
  // A scenario the tuner builds in code and the simulator refuses names the study file.
  const tune::TuneResult r = [&] {
    try {
      return tune::tune(file.study, options, callbacks, sampled);
    } catch (const InputError& e) {
      throw e.located(o.common.study);
    }
  }();
  char end[160];  // the search has ended: 100%
  std::snprintf(end, sizeof end, "search ended (%s), %d evaluations, best value %.3f s", tune::to_string(r.termination),
                r.evaluations, r.best_eval.value);
  line.update(end, 1.0);
  line.done();

  TuneOutcome outcome{r, std::nullopt, {}, io::resolved_study_toml(io::tuned_study(r, file, options))};
  const tune::Designs designs = tune::summarize_designs(r, options, file.study.simulation.horizon);
  if (!root) {  // rank 0 certifies, writes and prints
    outcome.tune_json = io::tune_json(r, designs, file.study, options, o.common.study, std::nullopt, nullptr);
    return outcome;
  }
  if (!write) {
    outcome.certificate = certificate(o, hooks, base, options, r);
    outcome.tune_json = io::tune_json(r, designs, file.study, options, o.common.study, outcome.certificate, nullptr);
    return outcome;
  }
  io::OutputSet out(o.common.out);
  out.write("tuned.toml", outcome.tuned_toml);
  const auto order = tune::worst_first(r);
  for (std::size_t k = 0; k < order.size() && k < kWorstScenarios; ++k)
    out.write("worst/" + std::to_string(k + 1) + ".toml",
              io::resolved_study_toml(io::scenario_study(r, file, options, order[k])));
  out.write("history.csv", io::history_csv(r));
  if (!order.empty()) out.write("worst_runs.csv", io::worst_runs_csv(worst_runs(r, file.study, options, order.front())));
  const bool has_front = options.objective == tune::Objective::kFront;
  std::vector<io::TuneFrontRow> front;
  if (has_front) {
    front = front_rows(r, file, options, hooks);
    std::vector<std::string> axes;
    for (tune::FrontAxis a : options.front_axes) axes.emplace_back(tune::to_string(a));
    out.write("front.csv", io::front_csv(front, axes, r.names));
  }
  std::string why;
  std::vector<Figure> wanted = tune_figures(out.staging_path("history.csv"), out.staging_path("worst_runs.csv"),
                                            r.w.empty() ? "" : r.w[r.best_eval.worst].label,
                                            r.best_eval.runs.empty() ? 0.01 : r.best_eval.runs.front().tolerance);
  std::vector<std::string> axes;
  for (tune::FrontAxis a : options.front_axes) axes.emplace_back(tune::to_string(a));
  if (has_front && !r.front.empty()) wanted.push_back(front_figure(front, axes));
  const std::vector<std::string> drawn = draw_figures(hooks.figures, out, wanted, &why);
  std::string figures = drawn.empty() ? "no figures: " + why : "";
  for (const std::string& f : drawn) figures += (figures.empty() ? "" : ",") + f;
  outcome.certificate = certificate(o, hooks, base, options, r);
  outcome.tune_json = io::tune_json(r, designs, file.study, options, o.common.study, outcome.certificate,
                                    has_front ? &front : nullptr);
  // The measurements, apart: tune.json holds only what the search found, the same bytes on
  // any thread count and any number of ranks.
  out.write("timing.json", io::timing_json_text(r, options.threads, world.size()));
  out.write("tune.json", outcome.tune_json.dump(2) + "\n");  // the marker (the file's text: tune_json_text)
  std::vector<std::string> replaces = {"worst", "front.csv"};
  replaces.insert(replaces.end(), kTuneFigureFiles.begin(), kTuneFigureFiles.end());
  out.commit(replaces);
  hooks.result(io::tune_text(r, options));
  hooks.result(io::certificate_text(outcome.certificate));
  if (!o.common.quiet)
    hooks.note("wrote " + escape_control(out.path()) + "/{tune.json,tuned.toml,timing.json,history.csv,worst/," + figures + "}");
  return outcome;
}

}  // namespace chaintune::workflow
