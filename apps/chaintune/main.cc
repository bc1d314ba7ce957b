// chaintune: simulate, verify and tune the finite-time switching tracking controller.
// Exit codes: 0 success, 2 bad input (file, key, value, command line), 3 verify --strict with a
// failing verdict, 130 interrupted, 1 any other failure.

#include <csignal>
#include <cstdio>
#include <exception>

#include "chaintune/core/error.h"
#include "cli.h"

namespace chaintune::app {
namespace {

int do_main(int argc, char** argv) {
  CLI::App app{"chaintune: finite-time switching tracking control of extended chained-form "
               "systems (simulate, verify, tune, montecarlo, sweep, pipeline, report)"};
  app.set_version_flag("--version", CHAINTUNE_VERSION);
  app.require_subcommand(1);
  Action action;
  add_figures_flag(app);
  add_simulate(app, action);
  add_verify(app, action);
  add_tune(app, action);
  add_montecarlo(app, action);
  add_sweep(app, action);
  add_pipeline(app, action);
  add_report(app, action);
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
  } catch (const chaintune::workflow::Interrupted&) {
    std::fprintf(stderr, "chaintune: interrupted; nothing written\n");
    return chaintune::workflow::kExitInterrupted;
  } catch (const chaintune::InputError& e) {
    std::fprintf(stderr, "chaintune: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chaintune: error: %s\n", chaintune::escape_control(e.what()).c_str());
    return 1;
  }
}
