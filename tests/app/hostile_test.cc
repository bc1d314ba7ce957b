// Hostile inputs of the newer commands (tune, montecarlo, sweep, pipeline, report), one test per
// class of defect: user strings never reach a shell or gnuplot's command line, thread counts are
// bounded before oneTBB sees them.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "app/cli_support.h"
#include "chaintune/core/error.h"
#include "chaintune/core/threads.h"
#include "chaintune/sim/batch.h"

namespace {

using namespace chaintune::testing;
const std::string kStudies = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/";

// Every entry of a folder (where a smuggled `touch` would have left a file).
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

bool has_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// Output folders and names built to break out of a quoted string, in the shell's syntax and in
// gnuplot's: $(...), backquotes (which gnuplot substitutes inside double quotes), both quotes, an
// @macro, and for labels a newline followed by gnuplot's own `system` command.
const std::string kEvilFolder = "out $(touch pwned_dollar) `touch pwned_backquote` it's \"q\" @m";

TEST(Hostile, NoUserStringRunsACommandAndTheFiguresAreStillDrawn) {
  REQUIRE_TOOL("gnuplot", "gnuplot-nox");
  if (!has_gnuplot()) GTEST_FAIL() << "gnuplot is a dependency (scripts/install-deps.sh installs gnuplot-nox)";
  const fs::path dir = temp_dir("shell");
  const fs::path cwd = dir / "cwd";  // the commands run here; nothing may appear in it
  fs::create_directories(cwd);
  const fs::path study = dir / "study.toml";
  std::ofstream(study) << "[simulation]\nhorizon = 2\ncontrol_period = 0.002\n"
                          "[controller.sub2]\nl = [1, 2, 3]\n"
                          "[montecarlo]\nsamples = 6\nworst = 1\n"
                          "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 3.0 }\n";
  // Monte Carlo: the folder names every figure's path (its figures are drawn by the report).
  const fs::path mc = dir / kEvilFolder;
  Result r = run("montecarlo " + sh_quote(study.string()) + " --out " + sh_quote(mc.string()) + " -q", cwd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(mc / "settling_hist.png"));
  EXPECT_TRUE(fs::exists(mc / "worst_run.png"));
  EXPECT_EQ(read_file(mc / "report.md").find("gnuplot is not installed"), std::string::npos);

  // A sweep: a label with newlines and gnuplot's `system`, a variant name with a backquote and
  // quotes, into the same kind of folder.
  const fs::path sweep = dir / "sweep.toml";
  std::ofstream(sweep) << "[sweep]\nstudy = \"study.toml\"\ntitle = \"t\"\n"
                          "[sweep.axis]\nkey = \"simulation.control_period\"\n"
                          "label = \"period\\nsystem 'touch pwned_label'\\nset title 'x\"\n"
                          "values = [0.001, 0.002]\n"
                          "[[sweep.variant]]\nname = \"a `touch pwned_name` b' @m\"\n";
  const fs::path sw = dir / ("sweep " + kEvilFolder);
  r = run("sweep " + sh_quote(sweep.string()) + " --out " + sh_quote(sw.string()) + " -q", cwd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(sw / "vs_axis.png"));

  EXPECT_TRUE(entries(cwd).empty()) << "a command ran: " << entries(cwd).front();
  for (const fs::path& d : {dir, mc, sw})
    for (const auto& name : entries(d)) EXPECT_EQ(name.rfind("pwned", 0), std::string::npos) << d << "/" << name;
  fs::remove_all(dir);
}

TEST(Hostile, AThreadCountOneTbbCannotTakeAndASeedOutOfRangeAreRefusedBeforeAnythingIsWritten) {
  const fs::path dir = temp_dir("threads");
  const std::vector<std::string> commands = {
      "montecarlo " + kStudies + "robustness/study.toml --samples 4",
      "tune " + kStudies + "tuning/study.toml",
      "sweep " + kStudies + "sampling/sweep.toml",
      "pipeline " + kStudies + "flagship/pipeline.toml",
  };
  for (const char* threads : {"100000", "4097", "-1"}) {
    for (const auto& c : commands) {
      const fs::path out = dir / "out";
      const Result r = run(c + " --out " + out.string() + " --threads " + threads + " -q");
      EXPECT_EQ(r.code, 2) << c << " --threads " << threads << ": " << r.err;
      EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_FALSE(fs::exists(out)) << c;
    }
  }
  // A seed is what a study file takes, not a wrapped -1.
  for (const std::string& c : {"montecarlo " + kStudies + "robustness/study.toml --samples 4",
                               "tune " + kStudies + "tuning/study.toml"}) {
    for (const std::string seed : {"-1", "1e3", "9223372036854775808"}) {
      const Result r = run(c + " --out " + (dir / "seed").string() + " --seed " + seed + " -q");
      EXPECT_EQ(r.code, 2) << c << " --seed " << seed << ": " << r.err;
      EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(dir / "seed"));
    }
  }
  // The library bounds it too, for a program that builds its options in code.
  chaintune::sim::BatchOptions o;
  o.threads = 100000;
  EXPECT_THROW(o.validate(), chaintune::InputError);
  o.threads = chaintune::kMaxThreads;
  EXPECT_NO_THROW(o.validate());
  fs::remove_all(dir);
}

}  // namespace
