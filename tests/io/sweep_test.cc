// Sweep and pipeline files: strict loading, the runs they make (variant-major, each override
// applied), and gains carried from one study to another by overrides (the rows and the settling
// ranges: tests/workflow/sweep_rows_test.cc).

#include "chaintune/io/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/pipeline.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::io {
namespace {

namespace fs = std::filesystem;
const std::string kSource = CHAINTUNE_SOURCE_DIR;

// A sweep file in a temporary folder whose base study is the paper study.
std::string write_sweep(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("chaintune_sweep_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".toml");
  std::ofstream(p) << "[sweep]\nstudy = \"" << kSource << "/studies/paper/study.toml\"\n" << body;
  return p.string();
}

void expect_sweep_error(const std::string& body, const std::vector<std::string>& fragments) {
  const std::string path = write_sweep("bad", body);
  try {
    (void)sweep_runs(load_sweep(path));
    FAIL() << "accepted:\n" << body;
  } catch (const InputError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << "message: " << e.what() << "\nmissing: " << f;
  }
}

TEST(SweepFile, BadSweepsAreRefusedNamingFileLineAndKey) {
  expect_sweep_error("titel = \"x\"\n", {"bad.toml:3: sweep.titel", "unknown key"});
  expect_sweep_error("[[sweep.variant]]\nname = \"a\"\nsett = []\n", {"sweep.variant[0].sett", "unknown key"});
  expect_sweep_error("[[sweep.variant]]\nset = []\n", {"sweep.variant[0].name", "a name"});
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.control_period\"\nvalues = []\n", {"sweep.axis.values", "non-empty"});
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.control_period\"\nvalues = [0.001, \"x\"]\n", {"one kind"});
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.mode\"\nvalues = [true, 1]\n", {"sweep.axis.values", "one kind", "got a mixed array [true, 1]"});
  // NaN is no value to run at: said so, not taken for a mixed array.
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.control_period\"\nvalues = [0.001, nan]\n",
                     {"sweep.axis.values: expected numbers (not nan), strings or booleans, got nan"});
  expect_sweep_error("[sweep.axis]\nkey = \"\"\nvalues = [1.0]\n", {"sweep.axis.key: expected the study key to sweep", "got \"\""});
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.mode\"\n", {"sweep.axis.values: expected a non-empty array of values of one kind", "got none"});
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.control_period\"\nlog = true\nvalues = [0.0, 0.001]\n",
                     {"sweep.axis.log", "positive values"});
  expect_sweep_error("claim = [7.0]\n", {"sweep.claim", "an array of 2"});
  // A variant whose overrides the loader refuses: the sweep file, the variant and the key.
  expect_sweep_error("[[sweep.variant]]\nname = \"fast\"\nset = ['controller.law=\"pid\"']\n",
                     {"bad.toml: variant \"fast\"", "controller.law", "\"theorem5\""});
  // An axis value the loader refuses names the value.
  expect_sweep_error("[sweep.axis]\nkey = \"simulation.control_period\"\nvalues = [0.001, -1.0]\n",
                     {"at simulation.control_period = -1.0", "expected a finite number > 0"});
  expect_sweep_error("[[sweep.variant]]\nname = \"a\"\n[[sweep.variant]]\nname = \"a\"\n",
                     {"bad.toml:6: sweep.variant[1].name", "a name no other variant has"});
  expect_sweep_error("[[sweep.variant]]\nname = \"a\"\ngains_from = \"nowhere.toml\"\n",
                     {"sweep.variant[0].name: expected gains_from: an existing study file"});
  {
    const std::string path = write_sweep("nostudy", "");
    std::ofstream(path) << "[sweep]\nstudy = \"missing.toml\"\n";
    try {
      (void)load_sweep(path);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("nostudy.toml:2: sweep.study: expected an existing study file"), std::string::npos)
          << e.what();
    }
  }
  try {
    (void)load_sweep(kSource + "/studies/paper/study.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep: expected a [sweep] section"), std::string::npos) << e.what();
  }
}

TEST(SweepFile, RunsAreVariantMajorWithEveryOverrideApplied) {
  const std::string path = write_sweep(
      "grid",
      "set = ['metrics.tolerance=0.02']\n"
      "[sweep.axis]\nkey = \"simulation.control_period\"\nvalues = [0.001, 0.002, 0.004]\n"
      "[[sweep.variant]]\nname = \"filter\"\n"
      "[[sweep.variant]]\nname = \"relay\"\nset = ['controller.law=\"ism\"', 'metrics.tolerance=0.5']\n");
  const SweepFile s = load_sweep(path, {"simulation.horizon=8"});
  const auto runs = sweep_runs(s);
  ASSERT_EQ(runs.size(), 6u);
  for (std::size_t j = 0; j < runs.size(); ++j) {
    EXPECT_EQ(runs[j].variant, j / 3);
    EXPECT_EQ(*runs[j].point, j % 3);
    const sim::Study& st = runs[j].study.study;
    EXPECT_EQ(st.simulation.control_period, s.axis->numbers[j % 3]);
    EXPECT_EQ(st.simulation.horizon, 8.0);  // the command line's override reaches every run
    // The sweep's set is every run's default; a variant's own value wins.
    EXPECT_EQ(st.metrics.tolerance, j < 3 ? 0.02 : 0.5);
    EXPECT_EQ(st.law, j < 3 ? control::Law::kTheorem5 : control::Law::kIntegralSlidingMode);
  }
}

TEST(GainOverrides, CarryTheGainsOfOneStudyToAnotherExactly) {
  control::Theorem5Gains g = control::Theorem5Gains::paper();
  g.set_k(-0.2345678901234567);
  g.sub1.l = {2.1, 0.3333333333333333};
  g.sub2.l = {0.1, 1.0 / 3.0, 7.25};
  g.sub2.beta = std::vector<double>{0.75, 1.3, 2.9};
  g.sub1.b = 1.7;
  g.sub2.delta = 0.45;
  const sim::Study moved = load_study(kSource + "/studies/robustness/study.toml", gain_overrides(g));
  sim::Study same = load_study(kSource + "/studies/robustness/study.toml");
  same.gains = g;
  EXPECT_EQ(resolved_study_toml(moved), resolved_study_toml(same));
  control::Theorem5Gains pq = control::Theorem5Gains::paper();
  pq.set_pq(3, 5);
  EXPECT_EQ(load_study(kSource + "/studies/tuning/study.toml", gain_overrides(pq)).gains.q(), 5);
}

TEST(SweepFile, AVariantRunsTheGainsOfAnotherStudy) {
  // gains_from = the committed tuned study: the run has its gains and law, and the variant's
  // own set still comes after.
  const std::string tuned = kSource + "/results/tuning/tuned.toml";
  const std::string path = write_sweep("gains", "[[sweep.variant]]\nname = \"tuned\"\ngains_from = \"" + tuned +
                                                    "\"\n[[sweep.variant]]\nname = \"tuned, ism\"\ngains_from = \"" +
                                                    tuned + "\"\nset = ['controller.law=\"ism\"']\n");
  const auto runs = sweep_runs(load_sweep(path));
  const sim::Study t = load_study(tuned);
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& r : runs) {
    EXPECT_EQ(r.study.study.gains.k(), t.gains.k());
    EXPECT_EQ(r.study.study.gains.sub2.l, t.gains.sub2.l);
  }
  EXPECT_EQ(runs[0].study.study.law, control::Law::kTheorem5);
  EXPECT_EQ(runs[1].study.study.law, control::Law::kIntegralSlidingMode);
  // The law travels with the gains.
  const auto o = gain_overrides(t.gains, control::Law::kIntegralSlidingMode);
  EXPECT_EQ(o.front(), "controller.law=\"ism\"");
}

TEST(PipelineFile, LoadsTheFlagshipAndRefusesBadBudgets) {
  const PipelineFile p = load_pipeline(kSource + "/studies/flagship/pipeline.toml");
  EXPECT_EQ(p.tune, kSource + "/studies/tuning/study.toml");
  EXPECT_GT(p.samples, 0);
  const fs::path dir = fs::temp_directory_path() / ("chaintune_pipeline_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto expect = [&](const std::string& body, const std::string& fragment) {
    std::ofstream(dir / "p.toml") << "[pipeline]\nverify = \"" << kSource << "/studies/paper/study.toml\"\ntune = \""
                                  << kSource << "/studies/tuning/study.toml\"\nmontecarlo = \"" << kSource
                                  << "/studies/robustness/study.toml\"\n"
                                  << body;
    try {
      (void)load_pipeline((dir / "p.toml").string());
      FAIL() << body;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect("samples = 0\n", "p.toml:5: pipeline.samples: expected an integer in [1,");
  expect("tune_max_time = -1.0\n", "pipeline.tune_max_time: expected a finite number > 0");
  expect("budget = 3\n", "pipeline.budget");
  std::ofstream(dir / "q.toml") << "[pipeline]\nverify = \"nowhere.toml\"\ntune = \"" << kSource
                                << "/studies/tuning/study.toml\"\nmontecarlo = \"" << kSource
                                << "/studies/robustness/study.toml\"\n";
  try {
    (void)load_pipeline((dir / "q.toml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q.toml:2: pipeline.verify: expected an existing study file"), std::string::npos)
        << e.what();
  }
  // A required study missing is named with what it must be (the list's note).
  std::ofstream(dir / "r.toml") << "[pipeline]\nverify = \"" << kSource << "/studies/paper/study.toml\"\n";
  try {
    (void)load_pipeline((dir / "r.toml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.tune: expected a study file, relative to the pipeline file, got none"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace chaintune::io
