// What no command may do to a user's files, whatever --out names: remove an input, replace the
// working directory, lose an earlier folder on a failed run. And the output folder's lock and
// staging names, which must hold under any TMPDIR and for any legal folder name.

// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation when these tests edit
// JSON (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive of the middle
// end, no array is indexed. Silenced for this test file, before its headers (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/cli_support.h"
#include <nlohmann/json.hpp>

#include "chaintune/io/outputs.h"

namespace {

using namespace chaintune::testing;
const std::string kStudies = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/";

// Every file below `dir`, with its content: what must be the same after a refused run.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? read_file(e.path()) : "<dir>";
  return out;
}

// A folder `case` holding a pipeline file and the studies it names (a user's working folder).
fs::path pipeline_case(const fs::path& dir) {
  const fs::path c = dir / "case";
  fs::create_directories(c);
  fs::copy_file(kStudies + "paper/study.toml", c / "paper.toml");
  fs::copy_file(kStudies + "tuning/study.toml", c / "tuning.toml");
  fs::copy_file(kStudies + "robustness/study.toml", c / "robustness.toml");
  std::ofstream(c / "pipeline.toml") << "[pipeline]\nverify = \"paper.toml\"\ntune = \"tuning.toml\"\n"
                                        "montecarlo = \"robustness.toml\"\nsamples = 4\n";
  return c;
}

TEST(Safety, APipelineNeverReplacesAFolderThatHoldsItsInputsOrTheWorkingDirectory) {
  const fs::path dir = temp_dir("safety_pipeline");
  const fs::path c = pipeline_case(dir);
  const auto before = tree(c);
  const auto no_working_folder = [&] {
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".pipeline"), std::string::npos) << e.path();
  };
  // The case folder itself, spelled as an absolute path (lexically nothing like "."), through a
  // symlink, and with a detour through "..".
  fs::create_directory_symlink(c, dir / "link");
  for (const fs::path& out : {c, dir / "link", c / ".." / "case" / "."}) {
    const Result r = run("pipeline " + (c / "pipeline.toml").string() + " --force -q --out " + out.string());
    EXPECT_EQ(r.code, 2) << out << r.err;
    EXPECT_NE(r.err.find("--out: expected a folder that holds none of the run's inputs"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(tree(c), before);
    no_working_folder();
  }
  // From inside the folder, --out ../case and --out .. name the working directory or a folder
  // that holds it (the pipeline file given by a path that leaves the folder, so that only the
  // working directory is at stake).
  fs::create_directories(dir / "elsewhere");
  fs::copy(c, dir / "elsewhere", fs::copy_options::recursive);
  const fs::path pipeline = dir / "elsewhere" / "pipeline.toml";
  for (const std::string& out : std::vector<std::string>{"../case", ".", ".."}) {
    const Result r = run("pipeline " + pipeline.string() + " --force -q --out " + out, c);
    EXPECT_EQ(r.code, 2) << out << r.err;
    EXPECT_NE(r.err.find("--out: expected a folder of its own (it is replaced whole), not the working directory"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(tree(c), before);
    no_working_folder();
  }
  fs::remove_all(dir);
}

TEST(Safety, NoCommandWritesIntoAFolderThatHoldsItsStudy) {
  const fs::path dir = temp_dir("safety_commands");
  fs::create_directories(dir / "case");
  const fs::path study = dir / "case" / "study.toml";
  std::ofstream(study) << "[simulation]\nhorizon = 2\ncontrol_period = 0.002\n"
                          "[montecarlo]\nsamples = 4\n"
                          "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 3.0 }\n";
  const std::string text = read_file(study);
  for (const std::string& cmd : std::vector<std::string>{"simulate", "verify", "montecarlo"}) {
    const Result r = run(cmd + " " + study.string() + " --force -q --out " + (dir / "case").string());
    EXPECT_EQ(r.code, 2) << cmd << r.err;
    EXPECT_NE(r.err.find("--out: expected a folder that holds none of the run's inputs"), std::string::npos) << r.err;
    EXPECT_EQ(read_file(study), text);
  }
  // A --gains-from file is an input too, and the parent of a study's folder holds the study.
  const std::string tuned = kStudies + "paper/study.toml";
  Result r = run("simulate " + study.string() + " --gains-from " + tuned + " --force -q --out " + kStudies);
  EXPECT_EQ(r.code, 2) << r.err;
  r = run("simulate " + study.string() + " --force -q --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(tree(dir / "case").size(), 1u);
  fs::remove_all(dir);
}

TEST(Safety, TheLockHoldsAcrossTmpdirsAndNeedsNone) {
  const fs::path dir = temp_dir("safety_lock");
  fs::create_directories(dir / "tmp_a");
  const fs::path out = dir / "out";
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 1\ncontrol_period = 0.002\n";
  const std::string study = (dir / "study.toml").string();
  {
    // Held by this process under one TMPDIR; a run under another (or none, or a file) sees it.
    setenv("TMPDIR", (dir / "tmp_a").c_str(), 1);
    const chaintune::io::FolderLock held(out.string());
    unsetenv("TMPDIR");
    for (const std::string& env : std::vector<std::string>{"TMPDIR=/nonexistent", "TMPDIR=" + study, "env -u TMPDIR"}) {
      const Result r = run("simulate " + study + " -q --out " + out.string(), {}, env);
      EXPECT_EQ(r.code, 2) << env << r.err;
      EXPECT_NE(r.err.find("--out: expected a folder no other chaintune run is writing into"), std::string::npos)
          << r.err;
    }
  }
  // Released, the same runs write, and leave no lock file behind.
  for (const std::string& env : std::vector<std::string>{"TMPDIR=/nonexistent", "TMPDIR=" + study}) {
    const Result r = run("simulate " + study + " -q --force --out " + out.string(), {}, env);
    EXPECT_EQ(r.code, 0) << env << r.err;
  }
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".chaintune-lock"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(Safety, AFolderNameOfAnyLegalLengthIsWritten) {
  const fs::path dir = temp_dir("safety_long");
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 1\ncontrol_period = 0.002\n"
                                       "[montecarlo]\nsamples = 3\n"
                                       "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 1.0 }\n";
  for (const std::size_t n : {240u, 255u}) {
    const fs::path out = dir / std::string(n, 'x');
    for (const std::string& cmd : std::vector<std::string>{"simulate", "montecarlo"}) {
      const Result r = run(cmd + " " + (dir / "study.toml").string() + " -q --force --no-figures --out " + out.string());
      EXPECT_EQ(r.code, 0) << n << " " << cmd << r.err;
      EXPECT_TRUE(fs::exists(out / "summary.json")) << n << " " << cmd;
    }
    fs::remove_all(out);
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(Safety, GarbageInTheTestSignalInjectsNothing) {
  const fs::path dir = temp_dir("safety_signal");
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 40\ncontrol_period = 0.002\n";
  for (const std::string& env : std::vector<std::string>{"CHAINTUNE_TEST_SIGNAL=1:HUP", "CHAINTUNE_TEST_SIGNAL=1x",
                                                        "CHAINTUNE_TEST_SIGNAL=0", "CHAINTUNE_TEST_SIGNAL=:INT"}) {
    const Result r = run("simulate " + (dir / "study.toml").string() + " -q", {}, env);
    EXPECT_EQ(r.code, 0) << env << r.err;
  }
  // A valid one still stops the run at its first check.
  EXPECT_EQ(run("simulate " + (dir / "study.toml").string() + " -q", {}, "CHAINTUNE_TEST_SIGNAL=1").code, 130);
  fs::remove_all(dir);
}

TEST(Safety, TheResolvedStudyOfSimulateHoldsEverySectionTheStudyHad) {
  const fs::path dir = temp_dir("safety_resolved");
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 2\ncontrol_period = 0.002\n"
                                       "[verify]\ninitial_half_width = [0.1, 0.2, 0.3, 0.4, 0.5]\n"
                                       "[montecarlo]\nsamples = 7\n"
                                       "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 1.0 }\n";
  ASSERT_EQ(run("simulate " + (dir / "study.toml").string() + " -q --out " + (dir / "out").string()).code, 0);
  const std::string resolved = read_file(dir / "out" / "study.resolved.toml");
  EXPECT_NE(resolved.find("initial_half_width = [ 0.10000000000000001, 0.20000000000000001"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("samples = 7"), std::string::npos) << resolved;
  fs::remove_all(dir);
}

TEST(Safety, AVariedKeyWithAGarbageIndexIsRefusedNamingIt) {
  const fs::path dir = temp_dir("safety_index");
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 2\ncontrol_period = 0.002\n"
                                       "[target]\ntype = \"sinusoid\"\n"
                                       "[montecarlo]\nsamples = 3\n"
                                       "[montecarlo.vary]\n\"target.omega[x]\" = { dist = \"uniform\", lo = 0.1, hi = 0.2 }\n";
  const Result r = run("montecarlo " + (dir / "study.toml").string() + " -q --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("target.omega[x]: expected an index of whole-number digits"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace

namespace {

// chaintune report of a folder whose files were changed by hand: each change chaintune would
// never write is refused with exit 2 and one line naming the file and the key or row.
TEST(Safety, ReportRefusesWhatChaintuneDidNotWrite) {
  const fs::path dir = temp_dir("safety_report");
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 4\ncontrol_period = 0.002\n"
                                       "[controller.sub2]\nl = [1, 2, 3]\n"
                                       "[montecarlo]\nsamples = 6\n"
                                       "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 1.0 }\n";
  const std::string study = (dir / "study.toml").string();
  ASSERT_EQ(run("montecarlo " + study + " -q --no-figures --out " + (dir / "mc").string()).code, 0);
  ASSERT_EQ(run("verify " + study + " -q --out " + (dir / "v").string()).code, 0);
  const std::string tuning = kStudies + "tuning/study.toml";
  ASSERT_EQ(run("tune " + tuning +
                " --set tune.global_evaluations=4 --set tune.local_evaluations=0 --set tune.rounds=1"
                " --set tune.adversary_evaluations=2 --set simulation.horizon=10 -q --no-figures --out " +
                (dir / "t").string()).code,
            0);
  const auto refused = [&](const fs::path& folder, const std::string& names) {
    const Result r = run("report " + folder.string() + " -q --no-figures");
    EXPECT_EQ(r.code, 2) << names << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  const auto copy = [&](const std::string& from, const std::string& to) {
    fs::remove_all(dir / to);
    fs::copy(dir / from, dir / to, fs::copy_options::recursive);
    return dir / to;
  };
  // A nan cell (montecarlo writes an unsettled time as an empty cell, never nan).
  fs::path f = copy("mc", "mc_nan");
  {
    std::string text = read_file(f / "samples.csv");
    const auto row = text.find('\n') + 1;
    const auto cell = text.find(',', row) + 1;
    text.replace(cell, text.find(',', cell) - cell, "nan");
    std::ofstream(f / "samples.csv", std::ios::trunc) << text;
  }
  refused(f, "samples.csv: expected a finite number, got 'nan'");
  // A sample count that is not a whole number.
  f = copy("mc", "mc_count");
  {
    auto j = nlohmann::json::parse(read_file(f / "summary.json"));
    j["samples"] = 16.5;
    std::ofstream(f / "summary.json", std::ios::trunc) << j.dump();
  }
  refused(f, (f / "summary.json").string() + ": samples: expected a whole number of samples, got 16.5");
  // No checks, and a verdict its checks contradict.
  f = copy("v", "v_empty");
  {
    auto j = nlohmann::json::parse(read_file(f / "verify.json"));
    j["checks"] = nlohmann::json::object();
    std::ofstream(f / "verify.json", std::ios::trunc) << j.dump();
  }
  refused(f, (f / "verify.json").string() + ": checks: expected the list of checks verify writes");
  f = copy("v", "v_verdict");
  {
    auto j = nlohmann::json::parse(read_file(f / "verify.json"));
    j["verdict"] = j["verdict"].get<std::string>() == "pass" ? "fail" : "pass";
    std::ofstream(f / "verify.json", std::ios::trunc) << j.dump();
  }
  refused(f, (f / "verify.json").string() + ": verdict: expected");
  // A cut row and a garbage cell in history.csv.
  f = copy("t", "t_cut");
  {
    std::string text = read_file(f / "history.csv");
    text.resize(text.size() - 20);
    std::ofstream(f / "history.csv", std::ios::trunc) << text;
  }
  refused(f, "history.csv:");
  f = copy("t", "t_garbage");
  {
    std::string text = read_file(f / "history.csv");
    const auto row = text.find('\n') + 1;
    text.insert(row, "x");
    std::ofstream(f / "history.csv", std::ios::trunc) << text;
  }
  refused(f, "history.csv:2: evaluation: expected a finite number");
  // A folder named tune.json, and a symlink loop.
  fs::create_directories(dir / "odd" / "tune.json");
  refused(dir / "odd", (dir / "odd" / "tune.json").string() + ": report: expected a JSON file chaintune wrote, got a folder");
  fs::create_symlink(dir / "loop_b", dir / "loop_a");
  fs::create_symlink(dir / "loop_a", dir / "loop_b");
  refused(dir / "loop_a", "DIR: expected a results folder");
  fs::remove_all(dir);
}

}  // namespace
