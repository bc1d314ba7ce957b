// The chaintune executable end to end: exit codes, one-line messages, nothing written on bad
// input, the three output files on success.

// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation when this file's tests
// build and parse JSON (nlohmann::json's object type with JSON_DIAGNOSTICS, down to its SAX
// parser): a known false positive of the middle end, no array is indexed. Silenced for this test
// file, before its headers, so that the instantiations it makes are covered.
#pragma GCC diagnostic ignored "-Warray-bounds"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli_support.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/verify/verifier.h"

namespace {

using namespace chaintune::testing;


TEST(Cli, SimulateWritesSummaryTrajectoryAndResolvedStudy) {
  const fs::path out = temp_dir("ok");
  const Result r = run("simulate " + kPaper + " --out " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream js(out / "summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_TRUE(j.contains("settling_time"));
  EXPECT_TRUE(j["settling_time"]["subsystem1"].is_number());
  EXPECT_TRUE(j["settling_time"].contains("overall"));
  EXPECT_EQ(j["peak_torque"].size(), 2u);
  EXPECT_FALSE(j["diverged"].get<bool>());
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,e1,ut1,e2,xt3,ut2,tau1,tau2,tau1r,tau2r,eps1,eps2,x1,x2,x3,u1,u2,x1r,x2r", 0), 0u);
  EXPECT_TRUE(fs::exists(out / "study.resolved.toml"));
  // The resolved study repeats the run exactly.
  const fs::path again = temp_dir("again");
  ASSERT_EQ(run("simulate " + (out / "study.resolved.toml").string() + " --out " + again.string() + " -q").code, 0);
  std::ifstream a(out / "summary.json"), b(again / "summary.json");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  // A non-empty folder is refused without --force.
  const Result refused = run("simulate " + kPaper + " --out " + out.string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--out: expected a new or empty folder (or --force)"), std::string::npos);
  EXPECT_EQ(run("simulate " + kPaper + " --out " + out.string() + " --force -q").code, 0);
  fs::remove_all(out);
  fs::remove_all(again);
}

TEST(Cli, NoFiguresDrawsNoneAndTheReportSaysSo) {
  // --no-figures hands the workflow no_renderer(): the same tables, no PNG, and the reason.
  const fs::path out = temp_dir("nofig");
  const Result r = run("sweep " + std::string(CHAINTUNE_SOURCE_DIR) + "/studies/baselines/sweep.toml --out " +
                       out.string() + " --no-figures -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(read_file(out / "report.md").find("No figures: figures are off; the tables above are complete."),
            std::string::npos);
  for (const auto& e : fs::recursive_directory_iterator(out)) EXPECT_NE(e.path().extension(), ".png") << e.path();
  EXPECT_NE(read_file(out / "report.md").find("| tuned gains (results/tuning) |"), std::string::npos);
}

TEST(Cli, ARedrawWithoutFiguresLeavesNoOldOnes) {
  // report --no-figures on a tune folder with its figures: the old PNGs go, so that none sits
  // beside a report that says there are none.
  const fs::path dir = temp_dir("redraw");
  fs::copy(fs::path(CHAINTUNE_SOURCE_DIR) / "results" / "tuning", dir, fs::copy_options::recursive);
  ASSERT_TRUE(fs::exists(dir / "convergence.png"));
  const Result r = run("report " + dir.string() + " --no-figures -q");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& e : fs::recursive_directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".png") << e.path();
  EXPECT_NE(read_file(dir / "report.md").find("figures are off"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "tune.json"));
}

// verify's runs on one worker thread or two: the same report, byte for byte.
TEST(Cli, VerifyGivesTheSameReportOnAnyThreadCount) {
  const fs::path one = temp_dir("verify1"), two = temp_dir("verify2");
  ASSERT_EQ(run("verify " + kPaper + " --set simulation.horizon=20 --threads 1 -q --out " + one.string()).code, 0);
  ASSERT_EQ(run("verify " + kPaper + " --set simulation.horizon=20 --threads 2 -q --out " + two.string()).code, 0);
  EXPECT_EQ(read_file(one / "verify.json"), read_file(two / "verify.json"));
  EXPECT_FALSE(read_file(one / "verify.json").empty());
  EXPECT_EQ(run("verify " + kPaper + " --threads -1 -q").code, 2);
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST(Cli, VerifyWritesReportsAndStrictExitsThreeOnAFailingVerdict) {
  const fs::path out = temp_dir("verify");
  // Fewer probe points and no corner runs keep this quick; the checks are the same.
  const std::string fast = " --set verify.initial_half_width=[0,0,0,0,0] --set verify.sphere_points=4";
  Result r = run("verify " + kPaper + fast + " --out " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.err;  // a report: exit 0 whatever the verdict
  std::ifstream js(out / "verify.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["verdict"].get<std::string>(), "fail");  // the printed l = (1, 1, 1) leave subsystem 2 unsettled
  bool found = false;
  for (const auto& c : j["checks"]) {
    EXPECT_TRUE(c.contains("id") && c.contains("subsystem") && c.contains("source") &&
                c.contains("status") && c.contains("value") && c.contains("bound") && c.contains("detail"));
    if (c["id"].get<std::string>() == "theorem5.finite_time_settling" && c["subsystem"] == 2) {
      found = true;
      EXPECT_EQ(c["status"].get<std::string>(), "fail");
    }
  }
  EXPECT_TRUE(found);
  std::ifstream md(out / "verify.md");
  std::string first;
  std::getline(md, first);
  EXPECT_NE(first.find("# Verification of"), std::string::npos);
  EXPECT_EQ(run("verify " + kPaper + fast + " --strict -q").code, 3);
  EXPECT_EQ(run("verify " + kPaper + fast + " --set controller.sub2.l=[1,2,3] --strict -q").code, 0);
  fs::remove_all(out);
}

TEST(Cli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const fs::path out = temp_dir("bad");
  const Result r = run("simulate " + kPaper + " --set controller.k=0.5 --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--set:1: controller.k: expected a finite number in (-0.5, 0], got 0.5"),
            std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));

  const Result missing = run("simulate /no/such/study.toml --out " + out.string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("simulate").code, 2);
  EXPECT_EQ(run("frobnicate x").code, 2);
}

TEST(Cli, WhatIsReadAndWhereItIsWrittenIsChecked) {
  const fs::path dir = temp_dir("read");
  fs::create_directories(dir);
  Result r = run("simulate " + dir.string());  // a folder is not a study file
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("STUDY: expected a study file (TOML), got a folder"), std::string::npos) << r.err;
  r = run("simulate " + kPaper + " --out ''");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out: expected a folder path, got an empty string"), std::string::npos) << r.err;
  // --set takes one value per occurrence, so STUDY may follow it.
  r = run("simulate --set simulation.horizon=2 " + kPaper + " -q");
  EXPECT_EQ(r.code, 0) << r.err;
  // A value that smuggles a newline is refused on one line, the newline escaped.
  r = run("simulate " + kPaper + " --set \"$(printf 'simulation.horizon=2\\n[controller]\\nk=-0.1')\"");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--set:1: simulation.horizon: expected one TOML value, got '2\\n[controller]"),
            std::string::npos) << r.err;
  fs::remove_all(dir);
}

// The names in `dir` (files and folders), sorted.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}


TEST(Cli, AWriteErrorLeavesNothingThatLooksWhole) {
  // A file-size limit of 64 KiB (ulimit -f counts 512-byte blocks) fails trajectory.csv
  // (about 2 MB) midway: exit 1, no output folder, no temporary folder left beside it.
  const fs::path parent = temp_dir("fsize");
  fs::create_directories(parent);
  const fs::path out = parent / "run";
  const std::string sim = kBinary + " simulate " + kPaper + " --set simulation.horizon=10 -q";
  int status = std::system(("bash -c 'ulimit -f 128; " + sim + " --out " + out.string() +
                            "' >/dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(listing(parent).empty()) << listing(parent).size();
  // Over an earlier complete run (--force): the earlier files stay as they were.
  ASSERT_EQ(std::system((sim + " --set simulation.horizon=4 --out " + out.string()).c_str()), 0);
  const std::string before = read_file(out / "summary.json");
  const auto files = listing(out);
  status = std::system(("bash -c 'ulimit -f 128; " + sim + " --out " + out.string() +
                        " --force' >/dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_EQ(listing(out), files);
  EXPECT_EQ(read_file(out / "summary.json"), before);
  EXPECT_EQ(listing(parent), std::vector<std::string>{"run"});
  // --force with a good run replaces every file of the set.
  ASSERT_EQ(std::system((sim + " --out " + out.string() + " --force").c_str()), 0);
  EXPECT_NE(read_file(out / "summary.json"), before);
  EXPECT_EQ(listing(out), files);
  fs::remove_all(parent);
}

TEST(Cli, ASignalMidRunStopsItAndRemovesItsTemporaryOutputs) {
  // SIGTERM a run that would take several seconds, at its second progress check (an injected
  // signal, CHAINTUNE_TEST_SIGNAL: a deterministic point, t = 32.8 s of 2000): it stops at its
  // next progress check, exits 130 and leaves neither the output folder nor its staging folder.
  const fs::path parent = temp_dir("signal");
  fs::create_directories(parent);
  const fs::path out = parent / "run";
  const fs::path code = parent / "code";
  const std::string cmd = "bash -c 'CHAINTUNE_TEST_SIGNAL=2:TERM " + kBinary + " simulate " + kPaper +
                          " --set simulation.horizon=2000 --set simulation.log_decimation=1 -q --out " +
                          out.string() + " 2>/dev/null; echo $? > " + code.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_file(code), "130\n");
  fs::remove(code);
  EXPECT_TRUE(listing(parent).empty()) << listing(parent).front();
  fs::remove_all(parent);
}

TEST(Cli, TuneWritesItsOutputsAndTheTunedStudyVerifies) {
  // A tiny budget on a short horizon: the outputs exist, parse and agree with each other.
  const fs::path out = temp_dir("tune");
  const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
  const std::string small =
      " --set simulation.horizon=30 --set 'tune.global_algorithm=\"direct_l\"' --set tune.global_evaluations=40 --set tune.local_evaluations=10"
      " --set tune.rounds=1 --set tune.adversary_evaluations=6 --set tune.adversary.initial_half_width=[0,0,0,0,0]";
  Result r = run("tune " + tuning + small + " --out " + out.string() + " -q --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream js(out / "tune.json");
  const auto j = nlohmann::json::parse(js);
  for (const char* key : {"best", "worst_case", "start", "lower_bound", "scenarios", "evaluations", "termination"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.contains("wall_time_s"));  // measurements are in timing.json
  std::ifstream ts(out / "timing.json");
  const auto timing = nlohmann::json::parse(ts);
  EXPECT_GT(timing["wall_time_s"].get<double>(), 0.0);
  EXPECT_EQ(timing["evaluations"], j["evaluations"]);
  EXPECT_EQ(j["best"].size(), 6u);
  EXPECT_TRUE(j["worst_case"]["settling_time"].contains("overall"));
  EXPECT_GT(j["lower_bound"]["subsystem1"].get<double>(), 0.0);
  for (const char* f : {"tuned.toml", "history.csv", "worst/1.toml"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  // The tuned study is accepted by simulate and verify; with the theorem's constraints on and a
  // feasible result, verify passes on it.
  EXPECT_EQ(run("simulate " + (out / "tuned.toml").string() + " -q").code, 0);
  ASSERT_TRUE(j["worst_case"]["feasible"].get<bool>());
  ASSERT_FALSE(j["worst_case"]["settling_time"]["overall"].is_null());
  EXPECT_EQ(run("verify " + (out / "tuned.toml").string() +
                " --set verify.sphere_points=4 --set verify.initial_half_width=[0,0,0,0,0] --strict -q")
                .code,
            0);
  // chaintune report draws the tune folder's page.
  ASSERT_EQ(run("report " + out.string() + " -q").code, 0);
  EXPECT_NE(read_file(out / "report.html").find("lower bound"), std::string::npos);
  // worst/1.toml replays the tuned design's worst scenario exactly: the same settling times.
  const fs::path replay = temp_dir("tune_replay");
  ASSERT_EQ(run("simulate " + (out / "worst/1.toml").string() + " -q --out " + replay.string()).code, 0);
  std::ifstream rs(replay / "summary.json");
  const auto summary = nlohmann::json::parse(rs);
  const std::string label = j["worst_case"]["worst_scenario"];
  bool found = false;
  for (const auto& sc : j["scenarios"])
    if (sc["label"] == label) {
      found = true;
      EXPECT_EQ(sc["tuned"]["settling_time"]["overall"], summary["settling_time"]["overall"]);
      EXPECT_EQ(sc["tuned"]["peak_torque"], summary["peak_torque"]);
    }
  EXPECT_TRUE(found);
  fs::remove_all(out);
  fs::remove_all(replay);
}

TEST(Cli, TheTuneCertificateIsItsOwnRecountOnFreshSamples) {
  // Twice: on W alone, and with sampled scenarios of the class in the objective (then T* is
  // the larger of W's worst and the sampled CVaR).
  for (const std::string extra : {"", " --set tune.sampled.samples=6 --set 'tune.objective=\"cvar\"' --set tune.risk_level=0.5"}) {
  SCOPED_TRACE(extra);
  // The tuning study with a [montecarlo] class: after a tiny search, 60 fresh samples with the
  // tuned gains. The recount: `montecarlo --gains-from tuned.toml --seed <certificate seed>`
  // draws the same samples; its rows that do not settle by T* are the violations, and the bound
  // solves P(Binomial(60, bound) <= violations) = 1 - confidence.
  const fs::path dir = temp_dir("tune_cert");
  fs::create_directories(dir);
  const fs::path study = dir / "study.toml";
  std::ofstream(study) << read_file(std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml")
                       << "\n[montecarlo]\nsamples = 10\nseed = 5\nworst = 1\n"
                          "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 2.0, hi = 3.0 }\n"
                          "\"imperfections.jitter\" = { dist = \"uniform\", lo = 0.0, hi = 0.2 }\n";
  const std::string small =
      " --set simulation.horizon=30 --set 'tune.global_algorithm=\"direct_l\"' --set tune.global_evaluations=40 --set tune.local_evaluations=10"
      " --set tune.rounds=1 --set tune.adversary_evaluations=6 --set tune.adversary.initial_half_width=[0,0,0,0,0]"
      " --set tune.certificate_samples=60" + extra;
  ASSERT_EQ(run("tune " + study.string() + small + " --out " + (dir / "tune").string() + " -q").code, 0);
  const auto j = nlohmann::json::parse(read_file(dir / "tune" / "tune.json"));
  const auto& c = j["certificate"];
  ASSERT_TRUE(c.contains("bound")) << c.dump();
  EXPECT_EQ(c["samples"].get<long>(), 60);
  const long k = c["violations"].get<long>();
  const double bound = c["bound"].get<double>();
  double cdf = 0.0;
  for (long i = 0; i <= k && k < 60; ++i)
    cdf += std::exp(std::lgamma(61.0) - std::lgamma(i + 1.0) - std::lgamma(61.0 - i) + i * std::log(bound) +
                    (60 - i) * std::log1p(-bound));
  if (k < 60) {
    EXPECT_NEAR(cdf, 1.0 - c["confidence"].get<double>(), 1e-9);
  }
  const Result mc = run("montecarlo " + study.string() + small + " --gains-from " + (dir / "tune" / "tuned.toml").string() +
                        " --samples 60 --seed " + std::to_string(c["seed"].get<std::uint64_t>()) + " -q --out " +
                        (dir / "mc").string());
  ASSERT_EQ(mc.code, 0) << mc.err;
  std::stringstream rows(read_file(dir / "mc" / "samples.csv"));
  std::string line;
  std::getline(rows, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = static_cast<std::size_t>(std::find(header.begin(), header.end(), "settling_time") - header.begin());
  const double t_star = c["claimed_settling_time"].is_number() ? c["claimed_settling_time"].get<double>() : INFINITY;
  long recount = 0, n = 0;
  for (std::string row; std::getline(rows, row); ++n) {
    std::vector<std::string> cells;
    for (std::stringstream r(row); std::getline(r, line, ',');) cells.push_back(line);
    cells.resize(header.size());
    if (cells[col].empty() || std::stod(cells[col]) > t_star) ++recount;
  }
  EXPECT_EQ(n, 60);
  EXPECT_EQ(recount, k);
  EXPECT_TRUE(std::isfinite(t_star)) << "a claim to certify";
  EXPECT_GT(k, 0) << "the class's jitter breaks the claim somewhere";
  EXPECT_LT(k, 60);
  if (!extra.empty()) {
    const auto& sampled = j["worst_case"]["sampled"];
    ASSERT_TRUE(sampled.is_object()) << j["worst_case"].dump();
    EXPECT_EQ(sampled["samples"].get<long>(), 6);
    EXPECT_EQ(c["claimed_settling_time"].get<double>(),
              std::max(j["worst_case"]["settling_time"]["overall"].get<double>(), sampled["value"].get<double>()));
  }
  fs::remove_all(dir / "tune");
  fs::remove_all(dir / "mc");
  if (!extra.empty()) {
    fs::remove_all(dir);
    continue;
  }
  // A study without [montecarlo] says why it has no certificate.
  ASSERT_EQ(run("tune " + std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml" + small + " --out " +
                (dir / "plain").string() + " -q")
                .code,
            0);
  const auto p = nlohmann::json::parse(read_file(dir / "plain" / "tune.json"));
  EXPECT_NE(p["certificate"]["none"].get<std::string>().find("[montecarlo]"), std::string::npos);
  fs::remove_all(dir);
  }
}

TEST(Cli, TuneRefusesAnInfiniteTorqueLimitAndAStudyWithoutTune) {
  const fs::path out = temp_dir("tune_bad");
  const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
  Result r = run("tune " + tuning + " --set actuator.tau_max=inf --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("actuator.tau_max: expected finite torque limits"), std::string::npos) << r.err;
  r = run("tune " + kPaper + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tune: expected a [tune] section"), std::string::npos) << r.err;
  r = run("tune " + tuning);  // --out is required
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, VerifyAndTuneRefuseABaselineLaw) {
  Result r = run("verify " + kPaper + " --set controller.law=ism");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("paper/study.toml: controller.law: expected \"theorem5\""), std::string::npos) << r.err;
  const fs::path out = temp_dir("tune_ism");
  r = run("tune " + std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml --set controller.law=ism --out " +
          out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("controller.law: expected \"theorem5\""), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A small Monte Carlo study on a short horizon, written next to the test's output.
fs::path small_montecarlo_study(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path study = dir / "mc.toml";
  std::ofstream(study) << "[simulation]\nhorizon = 4\ncontrol_period = 0.002\n"
                          "[controller.sub2]\nl = [1, 2, 3]\n"
                          "[disturbance.d1]\ntype = \"sine\"\namplitude = 0.1\nomega = 1\n"
                          "[montecarlo]\nsamples = 60\nchunk = 7\nworst = 3\n"
                          "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 3.0 }\n"
                          "\"disturbance.d1.amplitude\" = { dist = \"uniform\", lo = -0.1, hi = 0.1 }\n";
  return study;
}

TEST(Cli, MonteCarloWithoutVerifyHasTheSameSamplesAndSaysTheVerdictWasNotRun) {
  // --no-verify and [montecarlo] verify = false skip the nominal study's verification: the
  // samples are those of a verified run, byte for byte, and the summary and report say the
  // verdict was not run instead of giving one.
  const fs::path dir = temp_dir("mc_no_verify");
  const fs::path study = small_montecarlo_study(dir);
  ASSERT_EQ(run("montecarlo " + study.string() + " --out " + (dir / "verified").string() + " -q").code, 0);
  ASSERT_EQ(run("montecarlo " + study.string() + " --no-verify --out " + (dir / "flag").string() + " -q").code, 0);
  ASSERT_EQ(run("montecarlo " + study.string() + " --set montecarlo.verify=false --out " + (dir / "key").string() + " -q")
                .code,
            0);
  const auto verdict = [&](const char* name) {
    return nlohmann::json::parse(read_file(dir / name / "summary.json"))["nominal_verdict"].get<std::string>();
  };
  EXPECT_EQ(verdict("verified").rfind("pass", 0) == 0 || verdict("verified").rfind("fail", 0) == 0, true)
      << verdict("verified");
  for (const char* name : {"flag", "key"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(read_file(dir / name / "samples.csv"), read_file(dir / "verified" / "samples.csv"));
    EXPECT_EQ(verdict(name), "not run (montecarlo.verify = false or --no-verify)");
    EXPECT_NE(read_file(dir / name / "report.md").find("**Verification of the nominal study:** not run"),
              std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Cli, MonteCarloIsTheSameOnOneAndTwoThreadsAndAfterAKillAndResume) {
  const fs::path dir = temp_dir("mc");
  const fs::path study = small_montecarlo_study(dir);
  ASSERT_EQ(run("montecarlo " + study.string() + " --out " + (dir / "one").string() + " --threads 1 -q").code, 0);
  ASSERT_EQ(run("montecarlo " + study.string() + " --out " + (dir / "two").string() + " --threads 2 -q").code, 0);
  for (const char* f : {"samples.csv", "summary.json", "report.md", "worst/1.toml"})
    EXPECT_EQ(read_file(dir / "one" / f), read_file(dir / "two" / f)) << f;
  // Killed midway (SIGKILL: no cleanup at all), then resumed: byte-identical outputs. The kill
  // is injected at the 40th stop check (CHAINTUNE_TEST_SIGNAL=40:KILL), asked before each chunk:
  // 39 chunks of 7 samples are in the checkpoint, whatever the machine's speed.
  const std::string big = study.string() + " --samples 600 --threads 2 -q";
  ASSERT_EQ(run("montecarlo " + big + " --out " + (dir / "full").string()).code, 0);
  const std::string kill = "bash -c 'CHAINTUNE_TEST_SIGNAL=40:KILL " + kBinary + " montecarlo " + big + " --out " +
                           (dir / "killed").string() + "; true' 2>/dev/null";
  ASSERT_EQ(std::system(kill.c_str()), 0);
  const std::string rows = read_file(dir / "killed" / ".montecarlo.partial" / "samples.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 1 + 39 * 7);  // the header and 39 chunks
  EXPECT_FALSE(fs::exists(dir / "killed" / "summary.json"));
  const Result resumed = run("montecarlo " + big + " --out " + (dir / "killed").string() + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const char* f : {"samples.csv", "summary.json", "report.md", "worst/1.toml", "worst/3.toml"})
    EXPECT_EQ(read_file(dir / "full" / f), read_file(dir / "killed" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "killed" / ".montecarlo.partial"));
  fs::remove_all(dir);
}

// A checkpoint killed after 4 chunks of 7 samples (the 5th stop check), in `dir`/name.
void killed_run(const std::string& args, const fs::path& out) {
  const std::string kill = "bash -c 'CHAINTUNE_TEST_SIGNAL=5:KILL " + kBinary + " montecarlo " + args + " --out " +
                           out.string() + " -q; true' 2>/dev/null";  // (bash's "Killed" line)
  ASSERT_EQ(std::system(kill.c_str()), 0);
  ASSERT_TRUE(fs::exists(out / ".montecarlo.partial" / "samples.csv"));
}

TEST(Cli, ResumeNeverMixesTwoRuns) {
  // The fingerprint covers everything that determines a row: a resume with another [montecarlo]
  // class, other gains, or a CSV target whose bytes changed is refused, and the checkpoint is
  // left as it was.
  const fs::path dir = temp_dir("resume_mix");
  const fs::path study = small_montecarlo_study(dir);
  fs::create_directories(dir / "csv");
  {
    std::ofstream csv(dir / "csv" / "target.csv");
    csv << "t,x1r,x2r\n";
    for (int k = 0; k <= 60; ++k) csv << 0.1 * k << "," << 0.1 * k << "," << 0.05 * k << "\n";
  }
  std::string text = read_file(study);
  const fs::path csv_study = dir / "csv" / "study.toml";
  std::ofstream(csv_study) << text.substr(0, text.find("[montecarlo]")) << "[target]\ntype = \"csv\"\nfile = \"target.csv\"\n"
                           << text.substr(text.find("[montecarlo]"));
  struct Change {
    const char* what;
    fs::path study;
    std::string sets;
    std::function<void()> edit;
  };
  const std::vector<Change> changes = {
      {"a distribution", study, "",
       [&] {
         std::string t = read_file(study);
         t.replace(t.find("hi = 3.0"), 8, "hi = 2.5");
         std::ofstream(study) << t;
       }},
      {"a disturbance bound", study, " --set montecarlo.disturbance_bound=[0.5,1]", {}},
      {"the gains", study, " --set controller.sub1.b=2.5", {}},
      {"the CSV target's bytes", csv_study, "",
       [&] { std::ofstream(dir / "csv" / "target.csv", std::ios::app) << "6.1,6.1,3.05\n"; }},
  };
  for (const Change& c : changes) {
    SCOPED_TRACE(c.what);
    const fs::path out = dir / "out";
    fs::remove_all(out);
    killed_run(c.study.string(), out);
    const std::string before = read_file(out / ".montecarlo.partial" / "samples.csv");
    if (c.edit) c.edit();
    const Result r = run("montecarlo " + c.study.string() + c.sets + " --resume --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--resume: expected the interrupted run's study, class"), std::string::npos) << r.err;
    EXPECT_EQ(read_file(out / ".montecarlo.partial" / "samples.csv"), before);
    std::ofstream(study) << text;  // the study as it was, for the next change
  }
  fs::remove_all(dir);
}

TEST(Cli, ResumeRefusesACheckpointThatIsNotIntact) {
  // Every kind of damage to the checkpoint's rows is found before anything is computed: a row
  // deleted, duplicated or renumbered, the header changed, the file emptied, more rows than
  // samples. Each is refused (exit 2) naming the checkpoint and the row.
  const fs::path dir = temp_dir("resume_damage");
  const fs::path study = small_montecarlo_study(dir);
  const std::string args = study.string() + " --samples 30";
  const fs::path out = dir / "out";
  const fs::path rows = out / ".montecarlo.partial" / "samples.csv";
  killed_run(args, out);
  const std::string good = read_file(rows);
  std::vector<std::string> lines;
  {
    std::stringstream ss(good);
    for (std::string l; std::getline(ss, l);) lines.push_back(l + "\n");
  }
  ASSERT_EQ(lines.size(), 29u);  // the header and 28 samples
  const auto join = [](const std::vector<std::string>& ls) {
    std::string t;
    for (const auto& l : ls) t += l;
    return t;
  };
  auto deleted = lines, duplicated = lines, renumbered = lines, header = lines, many = lines;
  deleted.erase(deleted.begin() + 5);
  duplicated.insert(duplicated.begin() + 5, lines[5]);
  renumbered[7] = "99" + lines[7].substr(lines[7].find(','));
  header[0] = "index,something_else" + lines[0].substr(lines[0].find(',', 6));
  for (int k = 28; k < 32; ++k) many.push_back(std::to_string(k) + lines[1].substr(lines[1].find(',')));
  const std::vector<std::pair<std::string, std::string>> damage = {
      {"a deleted row", join(deleted)},     {"a duplicated row", join(duplicated)}, {"a renumbered row", join(renumbered)},
      {"a changed header", join(header)},   {"an emptied file", ""},                {"more rows than samples", join(many)}};
  for (const auto& [what, text] : damage) {
    SCOPED_TRACE(what);
    std::ofstream(rows, std::ios::binary | std::ios::trunc) << text;
    const Result r = run("montecarlo " + args + " --resume -q --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(rows.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--resume: expected"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_EQ(read_file(rows), text);  // a refused resume changes nothing
  }
  // A new run into the folder (without --resume or --force) is refused and keeps the checkpoint.
  std::ofstream(rows, std::ios::binary | std::ios::trunc) << good;
  EXPECT_EQ(run("montecarlo " + args + " -q --out " + out.string()).code, 2);
  EXPECT_EQ(read_file(rows), good);
  // Intact again, it resumes to what an uninterrupted run writes.
  std::ofstream(rows, std::ios::binary | std::ios::trunc) << good;
  ASSERT_EQ(run("montecarlo " + args + " --resume -q --out " + out.string()).code, 0);
  ASSERT_EQ(run("montecarlo " + args + " -q --out " + (dir / "full").string()).code, 0);
  EXPECT_EQ(read_file(out / "samples.csv"), read_file(dir / "full" / "samples.csv"));
  fs::remove_all(dir);
}

TEST(Cli, TwoRunsOnOneFolderDoNotInterleave) {
  // While one run holds the folder (here this test, with the same lock a run takes), a second
  // run on it is refused with one line naming the folder, and writes nothing.
  const fs::path dir = temp_dir("lock");
  const fs::path study = small_montecarlo_study(dir);
  const fs::path out = dir / "out";
  {
    const chaintune::io::FolderLock held(out.string());
    const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
    for (const std::string& cmd : {"montecarlo " + study.string(), "simulate " + study.string(), "tune " + tuning}) {
      const Result r = run(cmd + " -q --out " + out.string());
      EXPECT_EQ(r.code, 2) << cmd;
      EXPECT_NE(r.err.find(out.string() + ": --out: expected a folder no other chaintune run is writing into"),
                std::string::npos)
          << r.err;
      EXPECT_FALSE(fs::exists(out)) << cmd;
    }
  }
  EXPECT_EQ(run("montecarlo " + study.string() + " -q --out " + out.string()).code, 0);  // released
  fs::remove_all(dir);
}

TEST(Cli, ReportReadsResultsThroughCheckedAccessors) {
  // Tampered results files: a key removed, a value of another type, a summary that contradicts
  // its samples.csv. Each is bad input (exit 2) naming the file and the key's path, and
  // nothing is written (no report without its table).
  const fs::path dir = temp_dir("report_tamper");
  const fs::path study = small_montecarlo_study(dir);
  ASSERT_EQ(run("montecarlo " + study.string() + " --samples 16 -q --out " + (dir / "mc").string()).code, 0);
  fs::copy(std::string(CHAINTUNE_SOURCE_DIR) + "/results/robust_tuning", dir / "tune", fs::copy_options::recursive);
  fs::copy(std::string(CHAINTUNE_SOURCE_DIR) + "/results/flagship", dir / "flagship", fs::copy_options::recursive);
  fs::create_directories(dir / "verify");
  fs::copy(std::string(CHAINTUNE_SOURCE_DIR) + "/results/paper/verify.json", dir / "verify" / "verify.json");
  struct Tamper {
    std::string what, file, expected;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Tamper> cases = {
      {"samples claimed", "mc/summary.json", "samples: expected 16, the rows of samples.csv beside it, got 999",
       [](nlohmann::json& j) { j["samples"] = 999; }},
      {"a quantile removed", "mc/summary.json", "summary.json: settling_time.overall.p90: expected the keys and types",
       [](nlohmann::json& j) { j["settling_time"]["overall"].erase("p90"); }},
      {"a type changed", "tune/tune.json", "tune.json: worst_case.peak_torque: expected the keys and types",
       [](nlohmann::json& j) { j["worst_case"]["peak_torque"] = nlohmann::json(std::string("high")); }},
      {"the checks removed", "verify/verify.json", "key 'checks' not found", [](nlohmann::json& j) { j.erase("checks"); }},
      {"a stage's key removed", "flagship/tune/tune.json", "key 'lower_bound' not found",
       [](nlohmann::json& j) { j.erase("lower_bound"); }},
  };
  for (const Tamper& t : cases) {
    SCOPED_TRACE(t.what);
    const fs::path file = dir / t.file;
    const std::string original = read_file(file);
    nlohmann::json j = nlohmann::json::parse(original);
    t.edit(j);
    std::ofstream(file, std::ios::trunc) << j.dump(2);
    const fs::path folder = dir / t.file.substr(0, t.file.find('/'));
    const std::string before = fs::exists(folder / "report.html") ? read_file(folder / "report.html") : "";
    const Result r = run("report " + folder.string());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(t.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    EXPECT_EQ(fs::exists(folder / "report.html") ? read_file(folder / "report.html") : "", before);
    std::ofstream(file, std::ios::trunc) << original;
  }
  EXPECT_EQ(run("report " + (dir / "mc").string() + " -q").code, 0);  // intact again
  fs::remove_all(dir);
}

TEST(Cli, CtrlCReachesTheRunsOfALongSingleChunk) {
  // Four samples of a 20 000 s horizon are one chunk of four long runs: the stop must reach
  // the runs themselves (through their progress checks), not wait for the chunk to end. The
  // signal is injected at the 3rd stop check: the first is before the chunk, the others inside
  // the runs (every 16384 control samples). The run ends with 130 and keeps its checkpoint.
  const fs::path dir = temp_dir("longchunk");
  const std::string robustness = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robustness/study.toml";
  const Result mc = run("montecarlo " + robustness + " --samples 4 --set simulation.horizon=20000 --out " +
                            (dir / "mc").string(),
                        {}, "CHAINTUNE_TEST_SIGNAL=3");
  EXPECT_EQ(mc.code, 130) << mc.err;
  EXPECT_NE(mc.err.find("interrupted after 0 of 4 samples; continue with --resume"), std::string::npos) << mc.err;
  // The tuner: its search stops inside a candidate's runs and writes the best point so far.
  // Before the search, the band-scaling probes of the start gains make their own stop checks
  // (counted here by running them with a counting stop): the signal goes 4 checks after them.
  const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
  long probe_checks = 0;
  (void)chaintune::verify::band_scaling(chaintune::io::load_study(tuning, {"simulation.horizon=100"}), [&] {
    ++probe_checks;
    return false;
  });
  ASSERT_GT(probe_checks, 0);
  const Result tune = run("tune " + tuning + " --set simulation.horizon=100 --set tune.certificate_samples=0 -q --out " +
                              (dir / "tune").string(),
                          {}, "CHAINTUNE_TEST_SIGNAL=" + std::to_string(probe_checks + 4));
  ASSERT_EQ(tune.code, 0) << tune.err;
  // And a signal inside the probes ends the command there, with nothing written.
  const Result early = run("tune " + tuning + " --set simulation.horizon=100 -q --out " + (dir / "early").string(), {},
                           "CHAINTUNE_TEST_SIGNAL=" + std::to_string(probe_checks / 2));
  EXPECT_EQ(early.code, 130) << early.err;
  EXPECT_FALSE(fs::exists(dir / "early"));
  std::ifstream js(dir / "tune" / "tune.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["termination"].get<std::string>(), "stopped");
  // The signal lands inside the first search candidate's runs (checks 2 to 4 are in them): only
  // the start is counted. Were the stop asked only between evaluations, there would be more.
  EXPECT_EQ(j["evaluations"].get<int>(), 1);
  fs::remove_all(dir);
}

TEST(Cli, MonteCarloAcrossTwoMpiProcessesWritesWhatOneProcessWrites) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  const fs::path dir = temp_dir("mc_mpi");
  const fs::path study = small_montecarlo_study(dir);
  ASSERT_EQ(run("montecarlo " + study.string() + " --out " + (dir / "one").string() + " -q").code, 0);
  // OpenMPI's library keeps allocations until exit; under the sanitizer build LeakSanitizer
  // would count them as ours, so leak detection is off in the ranks (and only there).
  const std::string cmd = "mpirun -np 2 --allow-run-as-root --oversubscribe -x ASAN_OPTIONS=detect_leaks=0 " + kBinary +
                          " montecarlo " +
                          study.string() + " --threads 1 -q --out " + (dir / "mpi").string() + " >/dev/null 2>" +
                          (dir / "mpi.err").string();
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << read_file(dir / "mpi.err");
  for (const char* f : {"samples.csv", "summary.json", "report.md", "worst/1.toml"})
    EXPECT_EQ(read_file(dir / "one" / f), read_file(dir / "mpi" / f)) << f;
  fs::remove_all(dir);
}

TEST(Cli, TuneWritesTheSameBytesOnOneAndTwoThreadsAndAcrossTwoMpiProcesses) {
  // The population search with racing on the robust study, at a tiny budget: tune.json and
  // tuned.toml must be byte-identical on 1 and 2 threads and across 2 MPI ranks (each making
  // its share of every batch); the measurements differ and live in timing.json.
  const fs::path dir = temp_dir("tune_ranks");
  fs::create_directories(dir);
  const std::string study = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml";
  const std::string small =
      " --set tune.global_evaluations=30 --set tune.sampled.samples=16 --set tune.racing_samples=4"
      " --set tune.certificate_samples=20 --set tune.adversary_evaluations=6 --no-figures -q";
  ASSERT_EQ(run("tune " + study + small + " --threads 1 --out " + (dir / "one").string()).code, 0);
  ASSERT_EQ(run("tune " + study + small + " --threads 2 --out " + (dir / "two").string()).code, 0);
  for (const char* f : {"tune.json", "tuned.toml"})
    EXPECT_EQ(read_file(dir / "one" / f), read_file(dir / "two" / f)) << f;
  const auto j = nlohmann::json::parse(read_file(dir / "one" / "tune.json"));
  EXPECT_GT(j["evaluations"].get<int>(), 30);
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "two" / "timing.json"))["threads"], 2);
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  const std::string cmd = "mpirun -np 2 --allow-run-as-root --oversubscribe -x ASAN_OPTIONS=detect_leaks=0 " + kBinary +
                          " tune " + study + small + " --threads 1 --out " + (dir / "mpi").string() + " >/dev/null 2>" +
                          (dir / "mpi.err").string();
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << read_file(dir / "mpi.err");
  for (const char* f : {"tune.json", "tuned.toml"})
    EXPECT_EQ(read_file(dir / "one" / f), read_file(dir / "mpi" / f)) << f;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "mpi" / "timing.json"))["ranks"], 2);
  // A time limit could end the ranks' searches at different points: refused there, naming it.
  const std::string limited = "mpirun -np 2 --allow-run-as-root --oversubscribe -x ASAN_OPTIONS=detect_leaks=0 " + kBinary +
                              " tune " + study + small + " --max-time 60 --out " + (dir / "limited").string() +
                              " >/dev/null 2>" + (dir / "limited.err").string();
  EXPECT_EQ(WEXITSTATUS(std::system(limited.c_str())), 2);
  EXPECT_NE(read_file(dir / "limited.err").find("--max-time: expected no time limit under mpirun"), std::string::npos)
      << read_file(dir / "limited.err");
  EXPECT_FALSE(fs::exists(dir / "limited"));
  fs::remove_all(dir);
}

TEST(Cli, TheFrontStudyWritesItsFrontWithEachDesignsVerdict) {
  // studies/front at a tiny budget: front.csv (a design a row, its axes, value, verify verdict
  // and gains), tune.json's "front" with the same designs, and the figure; bad [tune.front]
  // keys are refused naming them, writing nothing.
  REQUIRE_TOOL("gnuplot", "gnuplot-nox");
  const fs::path dir = temp_dir("front");
  fs::create_directories(dir);
  const std::string study = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/front/study.toml";
  const std::string small = " --set tune.global_evaluations=16 --set tune.population=8 --set tune.sampled.samples=8"
                            " --set tune.certificate_samples=0 --set tune.adversary_evaluations=4 -q";
  const Result r = run("tune " + study + small + " --out " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "tune.json"));
  ASSERT_TRUE(j["front"].is_array());
  ASSERT_FALSE(j["front"].empty());
  std::stringstream csv(read_file(dir / "out" / "front.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("point,worst_w,sampled,value,verify,k,", 0), 0u) << line;
  std::size_t rows = 0;
  double previous = -1.0;
  while (std::getline(csv, line)) {
    ++rows;
    const double worst = std::stod(line.substr(line.find(',') + 1));
    EXPECT_GE(worst, previous);  // by the first axis
    previous = worst;
    EXPECT_TRUE(line.find(",pass,") != std::string::npos || line.find(",fail,") != std::string::npos) << line;
  }
  EXPECT_EQ(rows, j["front"].size());
  EXPECT_TRUE(fs::exists(dir / "out" / "front.png"));
  // The designs it includes (history rows 3 and 4: the first generation after the start) are on
  // the front or dominated by a design of it.
  std::stringstream history(read_file(dir / "out" / "history.csv"));
  std::vector<std::vector<std::string>> judged;
  for (std::string row; std::getline(history, row);) {
    std::vector<std::string> cells;
    std::stringstream r(row);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    judged.push_back(cells);
  }
  ASSERT_GT(judged.size(), 4u);
  for (std::size_t i : {3u, 4u}) {
    const double w = std::stod(judged[i][4]), sampled = std::stod(judged[i][10]);  // worst_cost, sampled_value
    bool covered = false;
    for (const auto& e : j["front"])
      covered = covered || (e["axes"]["worst_w"].get<double>() <= w && e["axes"]["sampled"].get<double>() <= sampled);
    EXPECT_TRUE(covered) << "included design " << i << ": " << w << ", " << sampled;
  }
  for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
           {"tune.front.axes=[\"worst_w\",\"speed\"]", "tune.front.axes"},
           {"tune.front.axes=[\"worst_w\",\"worst_w\"]", "tune.front.axes"},
           {"tune.front.include=[\"nowhere.toml\"]", "tune.front.include"}}) {
    const Result bad = run("tune " + study + small + " --set '" + set + "' --out " + (dir / "bad").string());
    EXPECT_EQ(bad.code, 2) << set << bad.err;
    EXPECT_NE(bad.err.find(key), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "bad"));
  }
  fs::remove_all(dir);
}

TEST(Cli, ARefusalOnOneMpiRankIsItsLineAndLeavesNothing) {
  // Seed 1 draws a valid period for sample 0 and one the loader refuses (not a whole number of
  // periods in the horizon) for sample 1, which only rank 1 of 2 makes: its refusal must reach
  // stderr as the usual line, and no folder is left behind.
  const fs::path dir = temp_dir("mc_mpi_refusal");
  fs::create_directories(dir);
  std::ofstream(dir / "bad.toml") << "[simulation]\nhorizon = 4\ncontrol_period = 0.002\n"
                                     "[montecarlo]\nsamples = 12\nchunk = 2\nseed = 1\n[montecarlo.vary]\n"
                                     "\"simulation.control_period\" = { dist = \"choice\", values = [0.002, 0.003] }\n";
  const Result one = run("montecarlo " + (dir / "bad.toml").string() + " -q --out " + (dir / "one").string());
  ASSERT_EQ(one.code, 2);
  ASSERT_NE(one.err.find("sample 1 makes a study the loader refuses"), std::string::npos) << one.err;
  // One process with a deep --out: the folders it created for the run go too.
  EXPECT_EQ(run("montecarlo " + (dir / "bad.toml").string() + " -q --out " + (dir / "x" / "y" / "z").string()).code, 2);
  EXPECT_FALSE(fs::exists(dir / "x"));
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  const std::string cmd = "mpirun -np 2 --allow-run-as-root --oversubscribe -x ASAN_OPTIONS=detect_leaks=0 " + kBinary +
                          " montecarlo " + (dir / "bad.toml").string() + " --threads 1 -q --out " + (dir / "mpi").string() +
                          " >/dev/null 2>" + (dir / "mpi.err").string();
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = read_file(dir / "mpi.err");
  EXPECT_NE(err.find("chaintune: " + (dir / "bad.toml").string() + ": montecarlo.vary: sample 1 makes a study the loader refuses"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir / "mpi"));
  fs::remove_all(dir);
}

TEST(Cli, AReplayedWorstMonteCarloSampleReproducesItsRow) {
  const fs::path dir = temp_dir("mc_replay");
  const fs::path study = small_montecarlo_study(dir);
  ASSERT_EQ(run("montecarlo " + study.string() + " --out " + (dir / "out").string() + " -q").code, 0);
  std::ifstream js(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(js);
  const long index = summary["worst"][0]["index"];
  ASSERT_EQ(run("simulate " + (dir / "out" / "worst" / "1.toml").string() + " -q --out " + (dir / "replay").string()).code, 0);
  std::ifstream rs(dir / "replay" / "summary.json");
  const auto replay = nlohmann::json::parse(rs);
  // The row of that sample in samples.csv: settling_time_1 is column 1 + 2 varied keys, then
  // settling_time_2, settling_time, peak_torque_1.
  std::ifstream csv(dir / "out" / "samples.csv");
  std::string line;
  std::getline(csv, line);
  bool found = false;
  while (std::getline(csv, line)) {
    if (line.rfind(std::to_string(index) + ",", 0) != 0) continue;
    found = true;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    const auto& t1 = replay["settling_time"]["subsystem1"];
    if (t1.is_null()) {
      EXPECT_EQ(cells[3], "");
    } else {
      EXPECT_EQ(std::stod(cells[3]), t1.get<double>());
    }
    EXPECT_EQ(std::stod(cells[6]), replay["peak_torque"][0].get<double>());
  }
  EXPECT_TRUE(found);
  fs::remove_all(dir);
}

TEST(Cli, AReplayedRobustnessSampleWithEveryImperfectionReproducesItsRow) {
  // The robustness class itself (noise, jitter, delay, input gains, periods, torque limits all
  // drawn), shortened: every worst sample, replayed alone by simulate, gives its row exactly.
  const fs::path dir = temp_dir("mc_replay_imp");
  const std::string study = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robustness/study.toml";
  ASSERT_EQ(run("montecarlo " + study + " --samples 24 --set simulation.horizon=4 --set montecarlo.worst=3 --out " +
                (dir / "out").string() + " -q")
                .code,
            0);
  std::ifstream csv(dir / "out" / "samples.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_LT(column("imperfections.jitter"), header.size());
  std::map<long, std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows[std::stol(cells[0])] = cells;
  }
  std::ifstream js(dir / "out" / "summary.json");
  const auto summary = nlohmann::json::parse(js);
  ASSERT_EQ(summary["worst"].size(), 3u);
  for (std::size_t w = 0; w < 3; ++w) {
    const long index = summary["worst"][w]["index"];
    const fs::path replay = dir / ("replay" + std::to_string(w));
    const std::string worst = (dir / "out" / "worst" / (std::to_string(w + 1) + ".toml")).string();
    ASSERT_EQ(run("simulate " + worst + " -q --out " + replay.string()).code, 0);
    std::ifstream rs(replay / "summary.json");
    const auto r = nlohmann::json::parse(rs);
    const std::vector<std::string>& row = rows.at(index);
    EXPECT_NE(r["engine"].get<std::string>().find("lanes"), std::string::npos) << "replayed in the lanes, as in the batch";
    EXPECT_EQ(std::stod(row[column("peak_torque_1")]), r["peak_torque"][0].get<double>()) << index;
    EXPECT_EQ(std::stod(row[column("peak_torque_2")]), r["peak_torque"][1].get<double>()) << index;
    for (int i = 1; i <= 2; ++i) {
      const auto& t = r["settling_time"]["subsystem" + std::to_string(i)];
      const std::string& cell = row[column("settling_time_" + std::to_string(i))];
      if (t.is_null()) {
        EXPECT_EQ(cell, "") << index;
      } else {
        EXPECT_EQ(std::stod(cell), t.get<double>()) << index;
      }
    }
  }
  fs::remove_all(dir);
}

TEST(Cli, TheMonteCarloReportLoadsInAHeadlessBrowserWithEveryFigure) {
  REQUIRE_TOOL("chromium", "chromium");
  REQUIRE_TOOL("gnuplot", "gnuplot-nox");
  const fs::path dir = temp_dir("mc_html");
  const fs::path study = small_montecarlo_study(dir);
  // A horizon long enough that samples settle, so every figure has something to show.
  ASSERT_EQ(run("montecarlo " + study.string() + " --set simulation.horizon=20 --out " + (dir / "out").string() + " -q").code, 0);
  const fs::path dom = dir / "dom.html";
  const std::string page = browser_dom(dir / "out" / "report.html", dom);
  ASSERT_FALSE(page.empty());
  // The page's own script counts the images that did not load, once the page has loaded.
  EXPECT_NE(page.find("data-broken-images=\"0\""), std::string::npos) << page.substr(0, 400);
  EXPECT_NE(page.find("data-images=\"5\""), std::string::npos);
  EXPECT_NE(page.find("<h2>Failure modes</h2>"), std::string::npos);
  for (const char* f : {"settling_hist.png", "settling_ecdf.png", "settling_vs_parameters.png", "worst_run.png", "worst_path.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  // chaintune report redraws the same page from the folder.
  const std::string before = read_file(dir / "out" / "report.html");
  fs::remove(dir / "out" / "report.html");
  fs::remove(dir / "out" / "settling_hist.png");
  ASSERT_EQ(run("report " + (dir / "out").string() + " -q").code, 0);
  EXPECT_EQ(read_file(dir / "out" / "report.html"), before);
  EXPECT_TRUE(fs::exists(dir / "out" / "settling_hist.png"));
  fs::remove_all(dir);
}

TEST(Cli, ReportDrawsVerifyAndRefusesOtherFolders) {
  const fs::path out = temp_dir("report_verify");
  ASSERT_EQ(run("verify " + kPaper + " --set verify.initial_half_width=[0,0,0,0,0] --set verify.sphere_points=4 --out " +
                out.string() + " -q")
                .code,
            0);
  ASSERT_EQ(run("report " + out.string() + " -q").code, 0);
  const std::string page = read_file(out / "report.html");
  EXPECT_NE(page.find("theorem5.finite_time_settling"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "report.md"));
  const Result r = run("report " + (out / "nothing").string());
  EXPECT_EQ(r.code, 2);
  fs::create_directories(out / "empty");
  EXPECT_EQ(run("report " + (out / "empty").string()).code, 2);
  fs::remove_all(out);
}

TEST(Cli, BadMonteCarloSectionsExitTwoNamingTheKey) {
  const fs::path dir = temp_dir("mc_bad");
  fs::create_directories(dir);
  auto attempt = [&](const std::string& text) {
    std::ofstream(dir / "s.toml") << text;
    return run("montecarlo " + (dir / "s.toml").string() + " --out " + (dir / "out").string());
  };
  Result r = attempt("[montecarlo.vary]\n\"initial.e1\" = { dist = \"cauchy\" }\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("montecarlo.vary.initial.e1.dist: expected one of \"uniform\""), std::string::npos) << r.err;
  r = attempt("[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 2, hi = 1 }\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected lo < hi"), std::string::npos) << r.err;
  r = attempt("[montecarlo]\nsamples = -3\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("montecarlo.samples: expected an integer in [1,"), std::string::npos) << r.err;
  r = attempt("[montecarlo.vary]\n\"initial.e9\" = { dist = \"uniform\", lo = 1, hi = 2 }\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown key 'e9'"), std::string::npos) << r.err;
  // One quantity under two spellings of its index: refused, naming both.
  r = attempt("[montecarlo.vary]\n\"target.omega[1]\" = { dist = \"uniform\", lo = 0.1, hi = 0.2 }\n"
              "\"target.omega[01]\" = { dist = \"uniform\", lo = 0.1, hi = 0.2 }\n"
              "[target]\ntype = \"sinusoid\"\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("each quantity varied once"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("target.omega[01]"), std::string::npos) << r.err;
  r = attempt("[montecarlo.vary]\n\"disturbance.d1.value\" = { dist = \"uniform\", lo = 1, hi = 2 }\n"
              "[disturbance.d1]\ntype = \"constant\"\nvalue = 0.5\n");
  EXPECT_EQ(r.code, 2);  // draws beyond the stated bound 0.5 of the study's own d1
  EXPECT_NE(r.err.find("montecarlo.disturbance_bound"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("<study>"), std::string::npos) << "the file, not a placeholder: " << r.err;
  EXPECT_NE(r.err.find((dir / "s.toml").string() + ": montecarlo.disturbance_bound"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  fs::remove_all(dir);
}

// One bad study file per class of error: exit code 2, the one-line message, nothing written.
struct BadStudy {
  const char* name;
  const char* text;
  const char* message;  // expected in stderr, after "FILE:"
};

class CliBadStudy : public ::testing::TestWithParam<BadStudy> {};

TEST_P(CliBadStudy, ExitsTwoWithTheMessageAndWritesNothing) {
  const BadStudy& b = GetParam();
  const fs::path dir = temp_dir(std::string("badstudy_") + b.name);
  fs::create_directories(dir);
  const fs::path study = dir / "study.toml";
  std::ofstream(study) << b.text;
  std::ofstream(dir / "t.csv") << "t,x1r,x2r\n0,0,0\n1,1,0\n0.5,2,0\n";
  const fs::path out = dir / "out";
  for (const char* cmd : {"simulate", "verify"}) {
    const Result r = run(std::string(cmd) + " " + study.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    // The message names the file the error is in (the study, or the CSV it points to).
    EXPECT_EQ(r.err.rfind("chaintune: " + dir.string() + "/", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Classes, CliBadStudy,
    ::testing::Values(
        BadStudy{"unknown_key", "[metrics]\ntolerence = 0.1\n", ":2: metrics.tolerence: expected a known key"},
        BadStudy{"wrong_type", "[simulation]\nhorizon = \"40\"\n", ":2: simulation.horizon: expected a finite number > 0, got \"40\""},
        BadStudy{"out_of_range", "[simulation]\ncontrol_period = -0.001\n", ":2: simulation.control_period: expected a finite number > 0, got -0.001"},
        BadStudy{"k_range", "[controller]\nk = 0.3\n", ":2: controller.k: expected a finite number in (-0.5, 0], got 0.3"},
        BadStudy{"gain", "[controller.sub1]\nb = 0\n", ":2: controller.sub1.b: expected a finite number > 0, got 0"},
        BadStudy{"p_even", "[controller]\np = 6\nq = 7\n", ":2: controller.p: expected an odd integer in [1, 1000001], got 6"},
        BadStudy{"nan", "[initial]\nut1 = nan\n", ":2: initial.ut1: expected a finite number, got nan"},
        BadStudy{"f1_zero", "[target]\ntype = \"sinusoid\"\nc = [0.2, 0]\namplitude = [0.5, 0]\n", ":2: target.type: expected |f1| > f1_margin"},
        BadStudy{"enum", "[simulation]\nintegrator = \"euler\"\n", "expected one of \"rk4\", \"dopri5\", \"rk78\", got \"euler\""},
        BadStudy{"dwell_text", "[metrics]\ndwell = \"10\"\n", ":2: metrics.dwell: expected a number of seconds > 0, or a percentage of the horizon in (0, 100] such as \"10%\", got \"10\""},
        BadStudy{"dwell_percent", "[metrics]\ndwell = \"150%\"\n", ":2: metrics.dwell: expected a number of seconds > 0, or a percentage"},
        BadStudy{"dwell_negative", "[metrics]\ndwell = -1\n", ":2: metrics.dwell: expected a number of seconds > 0, or a percentage of the horizon in (0, 100] such as \"10%\", got -1"},
        BadStudy{"dwell_long", "[simulation]\nhorizon = 5\n[metrics]\ndwell = 6\n", "metrics.dwell: expected at most the horizon 5 s, got 6"},
        BadStudy{"toml", "[simulation\n", ":1: invalid TOML"},
        BadStudy{"engine", "[simulation]\nengine = \"gpu\"\n", "simulation.engine: expected one of \"auto\", \"scalar\", \"lanes\", got \"gpu\""},
        BadStudy{"engine_lanes", "[simulation]\nengine = \"lanes\"\nintegrator = \"dopri5\"\n",
                 ":2: simulation.engine: expected \"auto\" or \"scalar\" for this study, which the lanes engine cannot run (an adaptive integrator; the lanes integrate with rk4), got \"lanes\""},
        BadStudy{"csv_time", "[target]\ntype = \"csv\"\nfile = \"t.csv\"\n", "t.csv:4: target.file: expected strictly increasing time"}),
    [](const ::testing::TestParamInfo<BadStudy>& i) { return std::string(i.param.name); });

}  // namespace

namespace {
using namespace chaintune::testing;

TEST(Cli, SimulateNamesItsEngineAndBothEnginesAgree) {
  // A run alone takes the scalar path by default; simulation.engine = "lanes" the lanes (as a
  // batch runs it). The two agree within the lanes engine's bounds, trajectory and summary.
  const fs::path lanes = temp_dir("engine_lanes"), scalar = temp_dir("engine_scalar");
  ASSERT_EQ(run("simulate " + kPaper + " -q --set simulation.horizon=12 --set simulation.engine=lanes --out " +
                lanes.string()).code, 0);
  ASSERT_EQ(run("simulate " + kPaper + " -q --set simulation.horizon=12 --out " + scalar.string()).code, 0);
  const auto a = nlohmann::json::parse(read_file(lanes / "summary.json"));
  const auto b = nlohmann::json::parse(read_file(scalar / "summary.json"));
  EXPECT_EQ(a["engine"].get<std::string>().rfind("lanes (", 0), 0u) << a["engine"];
  EXPECT_EQ(b["engine"].get<std::string>(), "scalar");
  EXPECT_NEAR(a["settling_time"]["subsystem1"].get<double>(), b["settling_time"]["subsystem1"].get<double>(), 1e-3);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(a["peak_torque"][i].get<double>(), b["peak_torque"][i].get<double>(), 1e-6);
  // The resolved study records the engine, and the trajectories have the same rows.
  EXPECT_NE(read_file(lanes / "study.resolved.toml").find("engine = 'lanes'"), std::string::npos);
  const std::string ta = read_file(lanes / "trajectory.csv"), tb = read_file(scalar / "trajectory.csv");
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), std::count(tb.begin(), tb.end(), '\n'));
  EXPECT_EQ(ta.substr(0, ta.find('\n')), tb.substr(0, tb.find('\n')));
  fs::remove_all(lanes);
  fs::remove_all(scalar);
}

TEST(Cli, GainsFromAnotherStudyAreThatStudysGainsExactly) {
  // The committed tuned study's gains, carried to the paper study, against the same gains
  // written out as --set values: the same run, bit for bit.
  const fs::path dir = temp_dir("gains_from");
  const std::string tuned = std::string(CHAINTUNE_SOURCE_DIR) + "/results/tuning/tuned.toml";
  ASSERT_EQ(run("simulate " + kPaper + " --gains-from " + tuned + " -q --out " + (dir / "a").string()).code, 0);
  // The same gains written out by hand from the tuned study's TOML.
  const std::string text = read_file(tuned);
  const auto value = [&text](const std::string& table, const std::string& key) {
    const std::size_t at = text.find(key + " = ", text.find(table));
    return text.substr(at + key.size() + 3, text.find('\n', at) - at - key.size() - 3);
  };
  ASSERT_EQ(run("simulate " + kPaper + " --set controller.k=" + value("[controller]", "k") +
                " --set 'controller.sub1.l=" + value("[controller.sub1]", "l") + "'" +
                " --set 'controller.sub2.l=" + value("[controller.sub2]", "l") + "'" +
                " -q --out " + (dir / "b").string()).code, 0);
  EXPECT_EQ(read_file(dir / "a" / "summary.json"), read_file(dir / "b" / "summary.json"));
  // --set after --gains-from wins; a missing file is bad input.
  ASSERT_EQ(run("simulate " + kPaper + " --gains-from " + tuned + " --set controller.k=-0.2 -q --out " +
                (dir / "c").string()).code, 0);
  EXPECT_NE(read_file(dir / "c" / "summary.json"), read_file(dir / "a" / "summary.json"));
  const Result r = run("simulate " + kPaper + " --gains-from " + (dir / "none.toml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.toml: cannot read the study file"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
