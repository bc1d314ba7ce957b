// chaintune: simulate, verify and tune the finite-time switching tracking controller.
// Exit codes: 0 success, 2 bad input (file, key, value, command line), 1 any other failure.

#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>

#include "chaintune/core/error.h"
#include "chaintune/core/threads.h"
#include "chaintune/io/study_file.h"
#include "commands.h"
#include "interrupt.h"

namespace chaintune::app {

CLI::Option* add_common_options(CLI::App& cmd, CommonOptions& o, bool out_required) {
  cmd.add_option("STUDY", o.study, "study file (TOML), see docs/study-file.md")->required();
  auto* out = cmd.add_option("--out", o.out, "output folder (created if missing)");
  if (out_required) out->required();
  // One value per --set, so that `--set k=v STUDY` leaves STUDY to the positional argument.
  cmd.add_option("--set", o.sets, "override a study key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cmd.add_option("--gains-from", o.gains_from,
                 "run the gains of another study (e.g. a tuned.toml) on this one; --set values come after");
  cmd.add_flag("--force", o.force, "write into an existing non-empty output folder");
  cmd.add_flag("-q,--quiet", o.quiet, "no progress or notes on stderr");
  return out;
}

std::vector<std::string> overrides(const CommonOptions& o) {
  std::vector<std::string> out;
  if (!o.gains_from.empty()) out = io::gain_overrides_from(o.gains_from);
  out.insert(out.end(), o.sets.begin(), o.sets.end());
  return out;
}

namespace {

int do_main(int argc, char** argv) {
  CLI::App app{"chaintune: finite-time switching tracking control of extended chained-form "
               "systems (simulate, verify, tune, montecarlo, sweep, pipeline, report)"};
  app.set_version_flag("--version", CHAINTUNE_VERSION);
  app.require_subcommand(1);
  // Bounded before oneTBB sees it (chaintune/core/threads.h).
  const CLI::Range threads_check(0, kMaxThreads);
  // A seed as a study file takes it: an integer in [0, 2^63 - 1] (CLI11 would wrap -1 into an
  // unsigned 2^64 - 1).
  const CLI::Validator seed_check(
      [](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 19 ||
            (text.size() == 19 && text > "9223372036854775807"))
          return "expected an integer in [0, 9223372036854775807], got " + text;
        return "";
      },
      "SEED");

  CommonOptions sim_opts;
  auto* sim = app.add_subcommand(
      "simulate", "one closed-loop run: summary.json, trajectory.csv, study.resolved.toml");
  auto* sim_out = add_common_options(*sim, sim_opts, false);
  std::function<int()> action;
  sim->callback([&] {
    sim_opts.out_given = sim_out->count() > 0;
    action = [&] { return run_simulate(sim_opts); };
  });

  VerifyOptions ver_opts;
  auto* ver = app.add_subcommand(
      "verify", "Theorem 5 / Lemma 4 conditions, a priori and on simulated runs: verify.json, verify.md");
  auto* ver_out = add_common_options(*ver, ver_opts.common, false);
  ver->add_flag("--strict", ver_opts.strict, "exit with code 3 when the verdict fails");
  ver->callback([&] {
    ver_opts.common.out_given = ver_out->count() > 0;
    action = [&] { return run_verify(ver_opts); };
  });

  TuneOptions tune_opts;
  auto* tun = app.add_subcommand(
      "tune", "min-max gain search under the worst bounded disturbance within the actuator limit: "
              "tune.json, tuned.toml, history.csv, worst/, figures");
  (void)add_common_options(*tun, tune_opts.common, true);
  tun->add_option("--seed", tune_opts.seed, "seed of the random search algorithms (default: tune.seed)")
      ->check(seed_check);
  tun->add_option("--threads", tune_opts.threads, "worker threads, 0 = every core (results do not depend on it)")
      ->check(threads_check);
  tun->add_option("--max-time", tune_opts.max_time, "wall-time limit in seconds (the best point so far is kept)")
      ->check(CLI::NonNegativeNumber);
  tun->callback([&] {
    tune_opts.common.out_given = true;
    action = [&] { return run_tune(tune_opts); };
  });

  MonteCarloOptions mc_opts;
  auto* mc = app.add_subcommand(
      "montecarlo", "robustness study of a [montecarlo] section: samples.csv, summary.json, report.md, worst/");
  (void)add_common_options(*mc, mc_opts.common, true);
  mc->add_option("--samples", mc_opts.samples, "number of samples (default: montecarlo.samples)")
      ->check(CLI::Range(1L, 100000000L));
  mc->add_option("--threads", mc_opts.threads, "worker threads, 0 = every core (results do not depend on it)")
      ->check(threads_check);
  mc->add_option("--seed", mc_opts.seed, "seed of the sample streams (default: montecarlo.seed)")
      ->check(seed_check);
  mc->add_flag("--resume", mc_opts.resume, "continue an interrupted run in --out");
  mc->callback([&] {
    mc_opts.common.out_given = true;
    action = [&] { return run_montecarlo(mc_opts); };
  });

  SweepOptions sw_opts;
  auto* sw = app.add_subcommand(
      "sweep", "the runs of a sweep file (variants x one swept key) in parallel: runs.csv, summary.json, "
               "report.md, report.html, figures");
  auto* sw_out = add_common_options(*sw, sw_opts.common, false);
  sw->add_option("--threads", sw_opts.threads, "worker threads, 0 = every core (results do not depend on it)")
      ->check(threads_check);
  sw->callback([&] {
    sw_opts.common.out_given = sw_out->count() > 0;
    action = [&] { return run_sweep(sw_opts); };
  });

  PipelineOptions pipe_opts;
  auto* pipe = app.add_subcommand(
      "pipeline", "the flagship run of a pipeline file: verify -> tune -> verify the tuned gains -> montecarlo of "
                  "both designs -> report.html");
  pipe->add_option("PIPELINE", pipe_opts.file, "pipeline file (TOML), e.g. studies/flagship/pipeline.toml")->required();
  pipe->add_option("--out", pipe_opts.out, "output folder (replaced whole once every stage has finished)")->required();
  pipe->add_flag("--force", pipe_opts.force, "replace an existing non-empty output folder");
  pipe->add_flag("-q,--quiet", pipe_opts.quiet, "no progress or notes on stderr");
  pipe->add_option("--tune-max-time", pipe_opts.tune_max_time, "the tune stage's wall-time limit in seconds")
      ->check(CLI::PositiveNumber);
  pipe->add_option("--samples", pipe_opts.samples, "Monte Carlo samples per design")->check(CLI::Range(1L, 100000000L));
  pipe->add_option("--threads", pipe_opts.threads, "worker threads, 0 = every core (results do not depend on it)")
      ->check(threads_check);
  pipe->callback([&] { action = [&] { return run_pipeline(pipe_opts); }; });

  ReportOptions rep_opts;
  auto* rep = app.add_subcommand("report", "(re)draws report.md, report.html and the figures of a results folder "
                                           "(montecarlo, tune or verify)");
  rep->add_option("DIR", rep_opts.dir, "the results folder")->required();
  rep->add_flag("-q,--quiet", rep_opts.quiet, "no notes on stderr");
  rep->callback([&] { action = [&] { return run_report(rep_opts); }; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "chaintune: %s (see --help)\n", chaintune::escape_control(e.what()).c_str());
    return 2;
  }
  return action();
}

}  // namespace
}  // namespace chaintune::app

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) then fails the write with EFBIG, which is reported and
  // cleaned up, instead of killing the process with SIGXFSZ mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    return chaintune::app::do_main(argc, argv);
  } catch (const chaintune::app::Interrupted&) {
    std::fprintf(stderr, "chaintune: interrupted; nothing written\n");
    return chaintune::app::kExitInterrupted;
  } catch (const chaintune::InputError& e) {
    std::fprintf(stderr, "chaintune: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chaintune: error: %s\n", chaintune::escape_control(e.what()).c_str());
    return 1;
  }
}
