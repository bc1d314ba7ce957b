#include "chaintune/workflow/figure.h"

#include "chaintune/core/error.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string_view>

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
    if (dir.empty()) dir.push_back('.');
    const std::string candidate = std::string(dir).append("/gnuplot");
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    if (colon == std::string_view::npos) return "";
    rest.remove_prefix(colon + 1);
  }
}

// Runs the scripts side by side, one gnuplot each, with no shell: gnuplot is started with an
// argument vector, so no path or name is ever parsed as a command line, and its standard
// streams go to /dev/null. True when every one exited 0.
bool run_scripts(const std::string& exe, const std::vector<std::string>& files) {
  bool ok = true;
  std::vector<pid_t> started;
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
  for (const pid_t pid : started) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  return ok;
}

std::string colour_of(const std::string& c) { return c.empty() ? "" : " lc rgb " + gp_string(c); }

std::string style_of(const Series& s) {
  using Style = Series::Style;
  static const char* const marks[] = {"7", "6", "2", "9"};
  const std::string mark = std::string(" pt ") + marks[static_cast<int>(s.mark)] + " ps " + format_number(s.width);
  const std::string line = " lw " + format_number(s.width) + (s.dashed ? " dt 2" : "");
  switch (s.style) {
    case Style::kLines: return " with lines" + line + colour_of(s.colour);
    case Style::kSteps: return " with steps" + line + colour_of(s.colour);
    case Style::kPoints: return " with points" + mark + colour_of(s.colour);
    case Style::kLinesPoints: return " with linespoints pt 7 ps 0.7" + line + colour_of(s.colour);
    case Style::kBoxes: {
      static const char* const fills[] = {" fs solid 0.7 border -1", " fs pattern 4", " fs transparent solid 0.25"};
      return std::string(" with boxes") + fills[static_cast<int>(s.fill)] + colour_of(s.colour);
    }
  }
  return "";
}

// The script of one figure; its series go to binary files named after `stem` (listed in
// `data`, removed once drawn: parsing text took seconds at 10,000 points).
std::string script(io::OutputSet& out, const Figure& f, const std::string& stem, std::vector<std::string>& data) {
  std::string gp = "set terminal pngcairo size " + std::to_string(f.width) + "," + std::to_string(f.height) +
                   " font '," + std::to_string(f.font) + "'\nset output " + gp_string(out.staging_path(f.file)) +
                   "\nset grid\n";
  const bool multi = f.panels.size() > 1 || !f.title.empty();
  if (multi)
    gp += "set multiplot layout " + std::to_string(f.rows) + "," + std::to_string(f.cols) +
          (f.title.empty() ? "" : " title " + gp_string(f.title) + " noenhanced") + "\n";
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const Panel& panel = f.panels[p];
    gp += "unset logscale\nunset arrow\nunset label\nset autoscale\nset format x '%g'\nset format y '%g'\n"
          "set xtics autofreq norotate\nset ytics autofreq\n";
    gp += "set xlabel " + gp_string(panel.xlabel) + " noenhanced\nset ylabel " + gp_string(panel.ylabel) + "\n";
    if (!panel.has_points()) {
      gp += "set title " + gp_string(panel.title + (panel.title.empty() ? "" : ": ") + panel.empty) +
            " noenhanced\nunset xtics\nunset ytics\nplot [0:1][0:1] 1/0 notitle\n";
      continue;
    }
    gp += "set title " + gp_string(panel.title) + " noenhanced\n";
    if (panel.log_x) gp += "set logscale x\n";
    if (panel.log_y) gp += std::string("set logscale y\n") + (panel.powers ? "set format y '10^{%L}'\n" : "");
    if (panel.x_range) gp += "set xrange [" + format_number(panel.x_range->first) + ":" + format_number(panel.x_range->second) + "]\n";
    if (panel.y_range) gp += "set yrange [" + format_number(panel.y_range->first) + ":" + format_number(panel.y_range->second) + "]\n";
    static const char* const keys[] = {"set key inside top right opaque box noenhanced",
                                       "set key outside right top vertical noenhanced",
                                       "set key outside top center horizontal noenhanced", "set key off"};
    gp += std::string(keys[static_cast<int>(panel.key)]) + "\n";
    if (panel.narrow) gp += "set xtics rotate by 30 right font ',7'\nset format x '%.3g'\n";
    if (panel.box_width > 0) gp += "set boxwidth " + format_number(panel.box_width) + "\n";
    if (!panel.x_labels.empty()) {
      gp += "set xtics (";
      for (std::size_t i = 0; i < panel.x_labels.size(); ++i)
        gp += (i ? ", " : "") + gp_string(panel.x_labels[i].second) + " " + format_number(panel.x_labels[i].first);
      gp += ") rotate by 30 right noenhanced font ',8'\n";
    }
    for (const Rule& r : panel.rules) {
      const std::string at = format_number(r.at);
      gp += r.vertical ? "set arrow from first " + at + ", graph 0 to first " + at + ", graph 1"
                       : "set arrow from graph 0, first " + at + " to graph 1, first " + at;
      gp += std::string(" nohead lw 2 dt ") + (r.dotted ? "3" : "2") + colour_of(r.colour) + " front\n";
      if (!r.label.empty())
        gp += "set label " + gp_string(r.label) + (r.vertical ? " at first " + at + ", graph 0.98 left offset 0.5,0"
                                                               : " at graph 0.99, first " + at + " right offset 0,0.6") +
              " noenhanced" + (r.colour.empty() ? "" : " tc rgb " + gp_string(r.colour)) + " front\n";
    }
    std::string plot;
    for (std::size_t k = 0; k < panel.series.size(); ++k) {
      const Series& s = panel.series[k];
      // Every point with a finite x: one without a y (NaN) breaks the line there.
      std::vector<double> xy;
      bool drawable = false;
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (std::isfinite(s.x[i])) {
          xy.push_back(s.x[i]);
          xy.push_back(std::isfinite(s.y[i]) ? s.y[i] : NAN);
          drawable = drawable || panel.drawable(s.x[i], s.y[i]);
        }
      if (!drawable) continue;  // gnuplot stops at an element without points
      const std::string name = stem + "_" + std::to_string(p) + "_" + std::to_string(k) + ".bin";
      io::BufferedFile file(out.staging_path(name));
      file.buffer().assign(reinterpret_cast<const char*>(xy.data()), xy.size() * sizeof(double));
      file.close();
      data.push_back(out.staging_path(name));
      plot += (plot.empty() ? "plot " : ", ") + gp_string(data.back()) + " binary format='%double%double' using 1:2" +
              style_of(s) + (s.title.empty() ? " notitle" : " title " + gp_string(s.title) + " noenhanced");
    }
    gp += plot + "\n";
  }
  if (multi) gp += "unset multiplot\n";
  return gp;
}

class Gnuplot final : public FigureRenderer {
 public:
  [[nodiscard]] std::string name() const override { return "gnuplot"; }
  [[nodiscard]] std::string unavailable() const override {
    return gnuplot_path().empty() ? "gnuplot is not installed" : "";
  }
  bool render(io::OutputSet& out, const std::vector<Figure>& figures) const override {
    const std::string exe = gnuplot_path();
    if (exe.empty()) return false;
    // The scripts name staging paths, so they are run and removed, not kept with the outputs.
    std::vector<std::string> scripts, data;
    for (std::size_t i = 0; i < figures.size(); ++i) {
      const std::string stem = "figure" + std::to_string(i);
      scripts.push_back(out.staging_path(stem + ".gp"));
      io::BufferedFile f(scripts.back());
      f.buffer() = script(out, figures[i], stem, data);
      f.close();
    }
    const bool ok = run_scripts(exe, scripts);
    std::error_code ec;
    for (const auto& f : scripts) std::filesystem::remove(f, ec);
    for (const auto& f : data) std::filesystem::remove(f, ec);
    return ok;
  }
};

class None final : public FigureRenderer {
 public:
  [[nodiscard]] std::string name() const override { return "no renderer"; }
  [[nodiscard]] std::string unavailable() const override { return "figures are off"; }
  bool render(io::OutputSet&, const std::vector<Figure>&) const override { return false; }
};

}  // namespace

bool Panel::drawable(double x, double y) const {
  return std::isfinite(x) && std::isfinite(y) && (!log_x || x > 0) && (!log_y || y > 0);
}

bool Panel::has_points() const {
  for (const Series& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (drawable(s.x[i], s.y[i])) return true;
  return false;
}

const FigureRenderer& gnuplot_renderer() {
  static const Gnuplot g;
  return g;
}

const FigureRenderer& no_renderer() {
  static const None n;
  return n;
}

std::vector<std::string> draw_figures(const FigureRenderer* renderer, io::OutputSet& out,
                                      const std::vector<Figure>& figures, std::string* why_not) {
  const FigureRenderer& r = renderer != nullptr ? *renderer : gnuplot_renderer();
  std::string why = r.unavailable();
  std::vector<std::string> names;
  if (why.empty() && figures.empty()) why = "nothing to draw";
  if (why.empty()) {
    if (r.render(out, figures)) {
      for (const Figure& f : figures) {
        out.add(f.file);
        names.push_back(f.file);
      }
    } else {
      why = r.name() + " failed";
    }
  }
  if (why_not != nullptr) *why_not = why;
  return names;
}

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

}  // namespace chaintune::workflow
