#include "cli.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "chaintune/core/threads.h"
#include "chaintune/workflow/figure.h"
#include "interrupt.h"

namespace chaintune::app {

CLI::Option* add_common_options(CLI::App& cmd, workflow::CommonOptions& o, bool out_required) {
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

CLI::Option* add_threads(CLI::App& cmd, std::optional<int>& threads) {
  return cmd.add_option("--threads", threads, "worker threads, 0 = every core (results do not depend on it)")
      ->check(CLI::Range(0, kMaxThreads));
}

const CLI::Validator& seed_check() {
  static const CLI::Validator check(
      [](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 19 ||
            (text.size() == 19 && text > "9223372036854775807"))
          return "expected an integer in [0, 9223372036854775807], got " + text;
        return "";
      },
      "SEED");
  return check;
}

namespace {

bool figures_off = false;  // --no-figures

// CHAINTUNE_TEST_SIGNAL=N[:INT|TERM|KILL], N a whole number >= 1; anything else ("2x",
// ":HUP", "0") injects nothing (docs/testing.md).
std::optional<std::pair<long, int>> injected_signal() {
  const char* text = std::getenv("CHAINTUNE_TEST_SIGNAL");
  if (text == nullptr || *text == '\0') return std::nullopt;
  const std::string s(text);
  const auto colon = s.find(':');
  const std::string count = s.substr(0, colon);
  if (count.empty() || count.size() > 12 || count.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const long at = std::strtol(count.c_str(), nullptr, 10);
  const std::string name = colon == std::string::npos ? "INT" : s.substr(colon + 1);
  int signal = 0;
  if (name == "INT") signal = SIGINT;
  else if (name == "TERM") signal = SIGTERM;
  else if (name == "KILL") signal = SIGKILL;
  if (at <= 0 || signal == 0) return std::nullopt;
  return std::pair{at, signal};
}

}  // namespace

void add_figures_flag(CLI::App& app) {
  // Given after the subcommand too (chaintune montecarlo STUDY --no-figures): the subcommands,
  // added after this, pass it up.
  app.fallthrough();
  app.add_flag("--no-figures", figures_off, "draw no figures (the reports say so and keep their tables)");
}

Terminal::Terminal() {
  if (figures_off) hooks_.figures = &workflow::no_renderer();
  hooks_.progress = [this](const std::string& label, const std::string& what, double fraction) {
    auto& line = lines_[label];
    if (!line) line = std::make_unique<ProgressLine>(label, false);
    line->update(what, fraction);
  };
  hooks_.progress_done = [this](const std::string& label) { lines_.erase(label); };
  hooks_.stop = [] {
    // For tests: CHAINTUNE_TEST_SIGNAL=N[:SIGNAL] sends this process SIGNAL (INT, TERM or
    // KILL; INT by default) at its N-th stop check, a deterministic point inside the work, as
    // if a user had pressed Ctrl-C (or killed it) there (docs/testing.md).
    static const auto injected = injected_signal();
    static std::atomic<long> checks{0};
    if (injected && ++checks == injected->first) std::raise(injected->second);
    return InterruptGuard::interrupted();
  };
  hooks_.on_result = [](const std::string& text) { std::fputs(text.c_str(), stdout); };
  hooks_.on_note = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
}

}  // namespace chaintune::app
