// The committed studies end to end at a tiny budget: each runs from the command line, its
// outputs exist and parse, and they agree with each other (a sweep row is what `simulate` of
// that variant gives; the pipeline's tuned study verifies; a replayed worst sample reproduces its
// row; every figure of the reports loads in a real browser).

// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON this file
// builds or parses (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive
// of the middle end, no array is indexed. Silenced for this file, before its headers, so that
// the instantiations it makes are covered (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>
#include <vector>

#include "app/cli_support.h"
#include "chaintune/io/study_file.h"
#include "chaintune/montecarlo/engine.h"
#include "chaintune/sim/batch.h"
#include "chaintune/workflow/workflow.h"
#include "sim/lanes_test_studies.h"

namespace {

using namespace chaintune::testing;
using nlohmann::json;
const std::string kStudies = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/";

json read_json(const fs::path& p) { return json::parse(read_file(p)); }

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(read_file(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    bool quoted = false;
    std::string cell;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.push_back(std::exchange(cell, ""));
      else cell += c;
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// Every <img> of the page is a file beside it, and (with Chromium) all of them load.
void expect_page_loads(const fs::path& page, std::size_t images) {
  REQUIRE_TOOL("gnuplot", "gnuplot-nox");  // the figures the page shows
  const std::string html = read_file(page);
  std::size_t n = 0;
  for (std::size_t at = html.find("<img src=\""); at != std::string::npos; at = html.find("<img src=\"", at + 1)) {
    const std::size_t from = at + 10, to = html.find('"', from);
    EXPECT_TRUE(fs::exists(page.parent_path() / html.substr(from, to - from))) << html.substr(from, to - from);
    ++n;
  }
  EXPECT_EQ(n, images) << page;
  REQUIRE_TOOL("chromium", "chromium");
  const std::string dom = browser_dom(page, page.parent_path() / "dom.html");
  ASSERT_FALSE(dom.empty()) << page;
  EXPECT_NE(dom.find("data-broken-images=\"0\""), std::string::npos) << page;
  EXPECT_NE(dom.find("data-images=\"" + std::to_string(images) + "\""), std::string::npos) << page;
}

TEST(Studies, TheRobustnessClassInTheLanesAgreesWithTheScalarPath) {
  // The first 24 samples of the committed robustness study (every imperfection drawn), in full:
  // the lanes under their vector maths against the scalar path. The same status always; settling
  // within 1e-3 s and peaks and ITAE within 1e-6 relative, except where the loop itself is that
  // sensitive (no further than 10 times what 1 ulp more in every pow, sin and cos of the scalar
  // path moves it, the argument of tests/sim/lanes_test.cc).
  using namespace chaintune;
  const auto base = io::StudyTemplate::load(kStudies + "robustness/study.toml");
  const montecarlo::Options o = *base.nominal().montecarlo;
  std::vector<std::string> keys;
  for (const auto& v : o.vary) keys.push_back(v.key);
  std::vector<sim::Study> lanes, scalar;
  for (long i = 0; i < 24; ++i) {
    lanes.push_back(base.with(keys, montecarlo::draws(o, i)).study);
    scalar.push_back(lanes.back());
    scalar.back().simulation.engine = sim::Engine::kScalar;
  }
  ASSERT_TRUE(sim::plan_batch(lanes).scalar.empty()) << "the lanes take the whole class";
  const auto a = sim::simulate_batch(scalar);
  const auto b = sim::simulate_batch(lanes);
  sim::BatchOptions nudged;
  nudged.lane_maths = sim::LaneMaths::kScalarNudged;
  const auto ulp = sim::simulate_batch(lanes, nudged);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    SCOPED_TRACE("sample " + std::to_string(i));
    EXPECT_TRUE(b[i].lanes);
    EXPECT_STREQ(sim::status(b[i]), sim::status(a[i]));
    const double d = sim::departure(b[i], a[i]);
    ASSERT_TRUE(std::isfinite(d)) << "a subsystem settles on one path only";
    if (d > 1.0) {
      EXPECT_LE(d, 10.0 * sim::departure(ulp[i], a[i]));
    }
  }
}

TEST(Studies, EverySweepRunsAndItsRowsAreWhatSimulateGives) {
  const fs::path dir = temp_dir("studies_sweeps");
  struct Case {
    std::string file, set;
    std::size_t runs, images;
  };
  // The baselines and the readings at their full horizon (under a second each); the sampling
  // sweep at 4 s (a whole number of every swept period).
  for (const Case& c : {Case{"baselines/sweep.toml", "", 6, 3}, Case{"paper/readings.toml", "", 14, 3},
                        Case{"sampling/sweep.toml", " --set simulation.horizon=4.0", 96, 1}}) {
    const fs::path out = dir / fs::path(c.file).parent_path().filename();
    const Result r = run("sweep " + kStudies + c.file + c.set + " -q --out " + out.string());
    ASSERT_EQ(r.code, 0) << c.file << ": " << r.err;
    const json summary = read_json(out / "summary.json");
    ASSERT_EQ(summary["runs"].size(), c.runs) << c.file;
    const auto csv = read_csv(out / "runs.csv");
    ASSERT_EQ(csv.size(), c.runs + 1) << c.file;
    expect_page_loads(out / "report.html", c.images);
    if (summary.contains("axis")) continue;
    // Every closed-loop row is what `chaintune simulate` of the base study with that variant's
    // overrides gives on the row's engine, number for number.
    for (std::size_t j = 0; j < c.runs; ++j) {
      const json& row = summary["runs"][j];
      const json& variant = summary["variants"][j];
      if (variant["model"] != "closed_loop") continue;
      std::string args = "simulate " + summary["study"].get<std::string>();
      for (const auto& s : summary["set"]) args += " --set '" + s.get<std::string>() + "'";
      if (!variant["gains_from"].get<std::string>().empty()) args += " --gains-from " + variant["gains_from"].get<std::string>();
      for (const auto& s : variant["set"]) args += " --set '" + s.get<std::string>() + "'";
      args += " --set 'simulation.engine=\"" + row["engine"].get<std::string>() + "\"'";
      const fs::path one = dir / (out.filename().string() + "_run" + std::to_string(j));
      ASSERT_EQ(run(args + " -q --out " + one.string()).code, 0) << args;
      const json sim = read_json(one / "summary.json");
      for (const char* k : {"subsystem1", "subsystem2", "overall"})
        EXPECT_EQ(row["settling_time"][k], sim["settling_time"][k]) << c.file << " row " << j << " " << k;
      EXPECT_EQ(row["peak_torque"], sim["peak_torque"]) << c.file << " row " << j;
      EXPECT_EQ(row["itae"][1].get<double>(), sim["subsystems"][1]["itae"].get<double>());
      // The dwell rule: settled exactly when the residual band is within the tolerance (the
      // default dwell is the residual window), and a band entered too late is named.
      for (int i = 0; i < 2; ++i) {
        const bool settled = !sim["settling_time"][i == 0 ? "subsystem1" : "subsystem2"].is_null();
        const double band = sim["subsystems"][i]["residual_band"].get<double>();
        EXPECT_EQ(settled, band <= sim["settling_time"]["tolerance"].get<double>()) << c.file << " row " << j;
        EXPECT_EQ(row["entered_too_late"][i].is_null(), sim["subsystems"][i]["not_settled"] != "entered too late to confirm");
      }
    }
  }
  // The readings' claim text follows each run's settling time of subsystem 1 against 7 s.
  const std::string report = read_file(dir / "paper" / "report.md");
  const json readings = read_json(dir / "paper" / "summary.json");  // kept: the loop runs over its member
  for (const json& row : readings["runs"]) {
    const json& t1 = row["settling_time"]["subsystem1"];
    ASSERT_FALSE(t1.is_null());
    char expect[96];
    std::snprintf(expect, sizeof expect, t1.get<double>() <= 7.0 ? "subsystem 1 settles at %.2f s <= 7 s"
                                                                  : "subsystem 1 settles at %.2f s, ",
                  t1.get<double>());
    EXPECT_NE(report.find(expect), std::string::npos) << expect;
  }
  // The sampling sweep says where settling is lost for each of its four variants.
  EXPECT_EQ(read_json(dir / "sampling" / "summary.json")["settling_range"].size(), 4u);
  fs::remove_all(dir);
}

// A pipeline file in `dir` whose tuning study searches a fixed number of evaluations (not a
// time limit, so the result does not depend on the machine's speed).
fs::path tiny_pipeline(const fs::path& dir) {
  fs::create_directories(dir);
  std::string tuning = read_file(kStudies + "tuning/study.toml");
  tuning = std::regex_replace(tuning, std::regex("global_evaluations = [0-9]+"), "global_evaluations = 14");
  tuning = std::regex_replace(tuning, std::regex("global_algorithm = \"[a-z_]+\""), "global_algorithm = \"direct_l\"");
  tuning = std::regex_replace(tuning, std::regex("local_algorithm = \"[a-z_]+\""), "local_algorithm = \"none\"");
  tuning = std::regex_replace(tuning, std::regex("rounds = [0-9]+"), "rounds = 1");
  tuning = std::regex_replace(tuning, std::regex("adversary_evaluations = [0-9]+"), "adversary_evaluations = 4");
  std::ofstream(dir / "tuning.toml") << tuning;
  // The robust stage: the robust tuning study at a budget as small, with 4 sampled scenarios
  // and a certificate on 20 fresh samples.
  std::string robust = read_file(kStudies + "robust_tuning/study.toml");
  robust = std::regex_replace(robust, std::regex("global_evaluations = [0-9]+"), "global_evaluations = 8");
  robust = std::regex_replace(robust, std::regex("local_evaluations = [0-9]+"), "local_evaluations = 6");
  robust = std::regex_replace(robust, std::regex("local_starts = [0-9]+"), "local_starts = 1");
  robust = std::regex_replace(robust, std::regex("rounds = [0-9]+"), "rounds = 1");
  robust = std::regex_replace(robust, std::regex("adversary_evaluations = [0-9]+"), "adversary_evaluations = 4");
  robust = std::regex_replace(robust, std::regex("certificate_samples = [0-9]+"), "certificate_samples = 20");
  robust = std::regex_replace(robust, std::regex("samples = 256"), "samples = 4");
  robust = std::regex_replace(robust, std::regex("racing_samples = [0-9]+"), "racing_samples = 2");
  std::ofstream(dir / "robust.toml") << robust;
  std::ofstream(dir / "pipeline.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"tuning.toml\"\n"
                                       << "montecarlo = \"" << kStudies << "robustness/study.toml\"\n"
                                       << "robust_tune = \"robust.toml\"\n"
                                       << "tune_max_time = 600.0\nsamples = 12\n";
  return dir / "pipeline.toml";
}

TEST(Studies, ThePipelineAtATinyBudgetWritesAReportWhoseStagesAgree) {
  const fs::path dir = temp_dir("studies_pipeline");
  const fs::path pipeline = tiny_pipeline(dir);
  const fs::path out = dir / "flagship";
  // Over an earlier folder (--force), named with a trailing slash.
  fs::create_directories(out);
  std::ofstream(out / "earlier.txt") << "x";
  const Result r = run("pipeline " + pipeline.string() + " --force --out " + out.string() + "/");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "earlier.txt"));  // the pipeline's folder is replaced whole
  for (int stage = 1; stage <= 9; ++stage)  // progress names each stage
    EXPECT_NE(r.err.find("stage " + std::to_string(stage) + " of 9"), std::string::npos) << r.err;
  const json summary = read_json(out / "summary.json");
  // The tuned study verifies, and the report says what verify said.
  EXPECT_EQ(read_json(out / "verify_tuned" / "verify.json")["verdict"], "pass");
  EXPECT_EQ(summary["tuned"]["verdict"], "pass");
  EXPECT_EQ(summary["paper"]["verdict"], read_json(out / "verify" / "verify.json")["verdict"]);
  // The report's tuned gains are the tuner's; the robust tuner started from its study's own.
  EXPECT_EQ(summary["tuned"]["gains"], read_json(out / "tune" / "tune.json")["best"]);
  const json robust_tune = read_json(out / "robust_tune" / "tune.json");
  EXPECT_EQ(summary["robust"]["gains"], robust_tune["best"]);
  EXPECT_EQ(robust_tune["start"]["parameters"]["sub2.l1"], chaintune::io::load_study((dir / "robust.toml").string()).gains.sub2.l[0]);
  EXPECT_EQ(summary["robust"]["verdict"], read_json(out / "verify_robust" / "verify.json")["verdict"]);
  EXPECT_EQ(summary["robust"]["sampled"]["samples"].get<long>(), 4);
  EXPECT_EQ(robust_tune["certificate"]["samples"].get<long>(), 20);
  // The three designs ran on the same Monte Carlo samples.
  EXPECT_EQ(read_json(out / "montecarlo" / "robust" / "summary.json")["seed"],
            read_json(out / "montecarlo" / "paper" / "summary.json")["seed"]);
  // The worst Monte Carlo sample of the tuned gains, replayed alone, reproduces its row.
  const json mc = read_json(out / "montecarlo" / "tuned" / "summary.json");
  const long index = mc["worst"][0]["index"];
  const fs::path replay = dir / "replay";
  ASSERT_EQ(run("simulate " + (out / "montecarlo" / "tuned" / "worst" / "1.toml").string() + " -q --out " +
                replay.string()).code, 0);
  const json one = read_json(replay / "summary.json");
  const auto samples = read_csv(out / "montecarlo" / "tuned" / "samples.csv");
  const auto& header = samples.front();
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  bool found = false;
  for (const auto& row : samples) {
    if (row[0] != std::to_string(index)) continue;
    found = true;
    EXPECT_EQ(std::stod(row[column("peak_torque_1")]), one["peak_torque"][0].get<double>());
    EXPECT_EQ(std::stod(row[column("peak_torque_2")]), one["peak_torque"][1].get<double>());
    const json& t2 = one["settling_time"]["subsystem2"];
    if (t2.is_null()) {
      EXPECT_EQ(row[column("settling_time_2")], "");
    } else {
      EXPECT_EQ(std::stod(row[column("settling_time_2")]), t2.get<double>());
    }
  }
  EXPECT_TRUE(found);
  // Every figure of the report exists and loads.
  expect_page_loads(out / "report.html", summary["figures"].size());
  EXPECT_EQ(summary["figures"].size(), 7u);
  // chaintune report redraws the same page from the folder.
  const std::string page = read_file(out / "report.html");
  fs::remove(out / "report.html");
  ASSERT_EQ(run("report " + out.string() + " -q").code, 0);
  EXPECT_EQ(read_file(out / "report.html"), page);
  // A stage file emptied of its keys, or with a key of another type, is refused naming that
  // file and the key's path in it (not the pipeline folder); restored, the report draws again.
  const std::string tune_json = read_file(out / "tune" / "tune.json");
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{}\n", "tune/tune.json: scenarios"},
           {[&] {
              json j = json::parse(tune_json);
              j["start"]["settling_time"]["overall"] = "high";
              return j.dump();
            }(),
            "tune/tune.json: start.settling_time.overall"}}) {
    std::ofstream(out / "tune" / "tune.json") << text;
    const Result bad = run("report " + out.string() + " -q");
    EXPECT_EQ(bad.code, 2) << bad.err;
    EXPECT_NE(bad.err.find(key), std::string::npos) << bad.err;
  }
  std::ofstream(out / "tune" / "tune.json") << tune_json;
  ASSERT_EQ(run("report " + out.string() + " -q").code, 0);
  // Nothing of the stages' working folder is left beside the output.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".flagship.pipeline"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Studies, AnInterruptedPipelineLeavesTheEarlierFolderAsItWas) {
  const fs::path dir = temp_dir("studies_pipeline_int");
  const fs::path pipeline = tiny_pipeline(dir);
  const fs::path out = dir / "flagship";
  fs::create_directories(out);
  std::ofstream(out / "earlier.txt") << "x";
  const fs::path code = dir / "code";
  // SIGINT at the 5th stop check (injected: CHAINTUNE_TEST_SIGNAL, inside the tune stage's
  // search): exit 130, nothing of the run left.
  const std::string cmd = "bash -c 'CHAINTUNE_TEST_SIGNAL=5 " + kBinary + " pipeline " + pipeline.string() +
                          " --force -q --out " + out.string() + " >/dev/null 2>&1; echo $? > " + code.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_file(code), "130\n");
  EXPECT_EQ(read_file(out / "earlier.txt"), "x");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"earlier.txt"});
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".pipeline"), std::string::npos) << e.path();
  // Interrupted with a deep --out whose parents did not exist: they are gone again too.
  const std::string deep = "bash -c 'CHAINTUNE_TEST_SIGNAL=5 " + kBinary + " pipeline " + pipeline.string() +
                           " -q --out " + (dir / "a" / "b" / "c").string() + " >/dev/null 2>&1; echo $? > " +
                           code.string() + "'";
  ASSERT_EQ(std::system(deep.c_str()), 0);
  EXPECT_EQ(read_file(code), "130\n");
  EXPECT_FALSE(fs::exists(dir / "a"));
  // "." is not a folder the pipeline may replace.
  const Result r = run("pipeline " + pipeline.string() + " --force --out .");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out: expected a folder of its own"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(Studies, APipelineLeavesAFolderThatSomeoneElseWroteIntoMeanwhile) {
  // The folder was empty (absent) at the start; while the stages run, another program writes
  // into it (injected at a deterministic point: when stage 2 starts). At the end the pipeline
  // must not replace it: it refuses, keeps what was written, and leaves no working folder.
  const fs::path dir = temp_dir("studies_pipeline_foreign");
  const fs::path pipeline = tiny_pipeline(dir);
  std::ofstream(pipeline) << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"tuning.toml\"\n"
                          << "montecarlo = \"" << kStudies << "robustness/study.toml\"\nsamples = 3\n";
  const fs::path out = dir / "out";
  chaintune::workflow::Hooks hooks;
  hooks.on_note = [&out](const std::string& line) {
    if (line.find("stage 2 of") == std::string::npos) return;
    fs::create_directories(out / "other_run");
    std::ofstream(out / "other_run" / "result.txt") << "theirs";
  };
  for (const bool force : {false, true}) {
    chaintune::workflow::PipelineOptions o;
    o.file = pipeline.string();
    o.out = out.string();
    o.force = force;
    try {
      (void)chaintune::workflow::pipeline(o, hooks);
      ADD_FAILURE() << "replaced a folder another program wrote into (force " << force << ")";
    } catch (const chaintune::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'other_run', which appeared in it during the run"), std::string::npos)
          << e.what();
    }
    EXPECT_EQ(read_file(out / "other_run" / "result.txt"), "theirs");
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".out.pipeline"), std::string::npos) << e.path();
    fs::remove_all(out);  // the second time, with --force over an absent folder: the same
  }
  fs::remove_all(dir);
}

TEST(Studies, ThePipelineRefusesBadInputBeforeWritingAnything) {
  const fs::path dir = temp_dir("studies_pipeline_bad");
  fs::create_directories(dir);
  std::ofstream(dir / "p.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"" << kPaper
                                << "\"\nmontecarlo = \"" << kStudies << "robustness/study.toml\"\n";
  Result r = run("pipeline " + (dir / "p.toml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tune: expected a [tune] section"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // An --out below a file is refused before any stage runs.
  std::ofstream(dir / "p.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"" << kStudies
                                << "tuning/study.toml\"\nmontecarlo = \"" << kStudies << "robustness/study.toml\"\n";
  std::ofstream(dir / "file") << "x";
  r = run("pipeline " + (dir / "p.toml").string() + " --out " + (dir / "file" / "sub").string());
  EXPECT_EQ(r.code, 2);  // an --out below a file
  EXPECT_NE(r.err.find("--out: expected a folder that can be created"), std::string::npos) << r.err;
  // A Monte Carlo study whose first sample the loader refuses is refused before verify and tune
  // run (it used to fail in stage 4, after both).
  std::ofstream(dir / "mc.toml") << read_file(kStudies + "robustness/study.toml")
                                 << "\"target.bogus\" = { dist = \"uniform\", lo = 0.0, hi = 1.0 }\n";
  std::ofstream(dir / "p.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"" << kStudies
                                << "tuning/study.toml\"\nmontecarlo = \"mc.toml\"\n";
  r = run("pipeline " + (dir / "p.toml").string() + " --out " + (dir / "deep" / "er" / "out").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("mc.toml: montecarlo.vary: sample 0 makes a study the loader refuses"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("target.bogus"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stage 1"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "deep")) << "nothing written, not even the parents of --out";
  fs::remove_all(dir);
}

}  // namespace
