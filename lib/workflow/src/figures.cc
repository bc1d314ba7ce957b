#include "chaintune/workflow/figures.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <vector>

extern char** environ;

namespace chaintune::workflow {

namespace {


// The first executable `gnuplot` on PATH, or "" (looked up without a shell).
std::string gnuplot_path() {
  const char* path = std::getenv("PATH");
  std::string_view rest = path != nullptr ? path : "/usr/bin:/bin";
  while (true) {
    const std::size_t colon = rest.find(':');
    std::string dir(rest.substr(0, colon));
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    if (colon == std::string_view::npos) return "";
    rest.remove_prefix(colon + 1);
  }
}

}  // namespace

std::string gp_string(const std::string& s) {
  // Single quotes: gnuplot substitutes neither backquoted commands nor @macros inside them, and
  // processes no backslash escapes; a quote is doubled. A newline or any other control character
  // would end the command line (and let what follows run as a command), so it becomes a space.
  std::string out = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') {
      out += "''";
    } else if (u < 0x20 || u == 0x7f) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

bool have_gnuplot() { return !gnuplot_path().empty(); }

bool run_gnuplot(io::OutputSet& out, const std::string& script_text) {
  return run_gnuplot(out, std::vector<std::string>{script_text});
}

bool run_gnuplot(io::OutputSet& out, const std::vector<std::string>& scripts) {
  // The scripts name staging paths, so they are run and removed, not kept with the outputs.
  std::vector<std::string> files;
  for (std::size_t i = 0; i < scripts.size(); ++i) {
    files.push_back(out.staging_path("figures" + std::to_string(i) + ".gp"));
    io::BufferedFile f(files.back());
    f.buffer() = scripts[i];
    f.close();
  }
  // No shell: gnuplot is started with an argument vector, so no path or name is ever parsed as
  // a command line. Its standard streams go to /dev/null. The scripts run side by side.
  const std::string exe = gnuplot_path();
  bool ok = !exe.empty();
  std::vector<pid_t> started;
  if (ok) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    for (const std::string& script : files) {
      std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>(script.c_str()), nullptr};
      pid_t pid = 0;
      if (posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ) == 0) {
        started.push_back(pid);
      } else {
        ok = false;
      }
    }
    posix_spawn_file_actions_destroy(&actions);
  }
  for (const pid_t pid : started) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  std::error_code ec;
  for (const std::string& script : files) std::filesystem::remove(script, ec);
  return ok;
}

std::string draw_tune_figures(io::OutputSet& out, const tune::TuneResult& r) {
  return draw_tune_figures(out, out.staging_path("history.csv"), out.staging_path("worst_runs.csv"),
                           r.w.empty() ? "" : r.w[r.best_eval.worst].label,
                           r.best_eval.runs.empty() ? 0.01 : r.best_eval.runs.front().tolerance);
}

std::string draw_tune_figures(io::OutputSet& out, const std::string& history, const std::string& runs,
                              const std::string& worst, double tol) {
  if (!have_gnuplot()) return "no figures: gnuplot is not installed";
  std::string gp =
      "set datafile separator ','\n"
      "set terminal pngcairo size 1000,600 font ',10'\n"
      "set grid\nset key inside top right opaque box\n";
  // Convergence: every candidate's value (its worst cost over W, or the sampled statistic when
  // larger: column 11, empty without sampled scenarios) and the incumbent's.
  gp += "set output " + gp_string(out.staging_path("convergence.png")) + "\n";
  gp += "set title 'Search: the value of each candidate (s; worst cost over W, or the sampled statistic if larger)'\n"
        "set xlabel 'evaluation'\nset ylabel 'value (s)'\nset logscale y\n"
        "plot " + gp_string(history) +
        " using 1:(strcol(3) eq 'search' && $6 == 1 ? (valid(11) && $11 > $5 ? $11 : $5) : 1/0) every ::1 with points pt 7 ps 0.5 lc 'gray40' title 'candidate (feasible)', "
        "'' using 1:(strcol(3) eq 'search' && $6 == 0 ? (valid(11) && $11 > $5 ? $11 : $5) : 1/0) every ::1 with points pt 2 ps 0.5 lc 'red' title 'candidate (violates a constraint)', "
        "'' using 1:(strcol(3) ne 'search' && strcol(3) ne 'start' ? $5 : 1/0) every ::1 with points pt 9 ps 0.5 lc 'orange' title 'adversary scenario', "
        "'' using 1:(strcol(3) eq 'search' || strcol(3) eq 'start' ? $8 : 1/0) every ::1 with steps lw 2 lc 'blue' title 'best (feasible first)'\n"
        "unset logscale y\n";
  // The worst disturbance found (of the tuned design's worst scenario).
  gp += "set output " + gp_string(out.staging_path("worst_disturbance.png")) + "\n";
  gp += "set title " + gp_string("Worst scenario for the tuned gains: " + worst) +
        "\nset xlabel 't (s)'\nset ylabel 'd'\n"
        "plot " + gp_string(runs) + " using 1:6 every ::1 with lines title 'd1', '' using 1:7 every ::1 with lines title 'd2'\n";
  // Errors of both designs on it.
  gp += "set output " + gp_string(out.staging_path("worst_errors.png")) + "\n";
  gp += "set terminal pngcairo size 1000,700 font ',10'\nset multiplot layout 2,1\nset logscale y\n"
        "set ylabel '|z|_{∞}'\nset format y '10^{%L}'\n";
  char band[64];
  std::snprintf(band, sizeof band, "%g", tol);
  gp += std::string("set title 'Subsystem 1 on the worst scenario (band ") + band + ")'\n"
        "plot " + gp_string(runs) + " using 1:2 every ::1 with lines lc 'red' title 'start gains', '' using 1:4 every ::1 with lines lc 'blue' title 'tuned gains', " +
        band + " with lines dt 2 lc 'gray' title 'band'\n";
  gp += "set title 'Subsystem 2 on the worst scenario'\n"
        "plot " + gp_string(runs) + " using 1:3 every ::1 with lines lc 'red' title 'start gains', '' using 1:5 every ::1 with lines lc 'blue' title 'tuned gains', " +
        band + " with lines dt 2 lc 'gray' title 'band'\n"
        "unset multiplot\n";
  if (!run_gnuplot(out, gp)) return "no figures: gnuplot failed";
  for (const char* f : {"convergence.png", "worst_disturbance.png", "worst_errors.png"}) out.add(f);
  return "convergence.png,worst_disturbance.png,worst_errors.png";
}

}  // namespace chaintune::workflow
