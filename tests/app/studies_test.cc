// The committed studies end to end at a tiny budget: each runs from the command line, its
// outputs exist and parse, and they agree with each other (a sweep row is what `simulate` of
// that variant gives; the pipeline's tuned study verifies; a replayed worst sample reproduces its
// row; every figure of the reports loads in a real browser).

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>
#include <vector>

#include "app/cli_support.h"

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
  const std::string html = read_file(page);
  std::size_t n = 0;
  for (std::size_t at = html.find("<img src=\""); at != std::string::npos; at = html.find("<img src=\"", at + 1)) {
    const std::size_t from = at + 10, to = html.find('"', from);
    EXPECT_TRUE(fs::exists(page.parent_path() / html.substr(from, to - from))) << html.substr(from, to - from);
    ++n;
  }
  EXPECT_EQ(n, images) << page;
  const std::string dom = browser_dom(page, page.parent_path() / "dom.html");
  if (dom.empty()) return;  // no Chromium here: the files above are what can be checked
  EXPECT_NE(dom.find("data-broken-images=\"0\""), std::string::npos) << page;
  EXPECT_NE(dom.find("data-images=\"" + std::to_string(images) + "\""), std::string::npos) << page;
}

TEST(Studies, EverySweepRunsAndItsRowsAreWhatSimulateGives) {
  const fs::path dir = temp_dir("studies_sweeps");
  struct Case {
    std::string file;
    std::size_t runs, images;
  };
  // Horizon 4 s: a whole number of every swept period, and short.
  for (const Case& c : {Case{"baselines/sweep.toml", 8, 3}, Case{"sampling/sweep.toml", 96, 1},
                        Case{"paper/readings.toml", 14, 3}}) {
    const fs::path out = dir / fs::path(c.file).parent_path().filename();
    const Result r = run("sweep " + kStudies + c.file + " --set simulation.horizon=4.0 -q --out " + out.string());
    ASSERT_EQ(r.code, 0) << c.file << ": " << r.err;
    const json summary = read_json(out / "summary.json");
    EXPECT_EQ(summary["runs"].size(), c.runs) << c.file;
    const auto csv = read_csv(out / "runs.csv");
    ASSERT_EQ(csv.size(), c.runs + 1) << c.file;
    for (std::size_t j = 0; j < c.runs; ++j) {
      EXPECT_EQ(csv[j + 1][1], summary["runs"][j]["variant"].get<std::string>());
      EXPECT_EQ(csv[j + 1][summary.contains("axis") ? 3 : 2], summary["runs"][j]["status"].get<std::string>());
    }
    expect_page_loads(out / "report.html", c.images);
  }
  // The baselines' integral sliding mode row against `simulate` of the same overrides.
  const fs::path replay = dir / "ism";
  ASSERT_EQ(run("simulate " + kPaper + " --set 'controller.sub2.l=[1, 2, 3]' --set controller.law=ism "
                "--set simulation.horizon=4.0 -q --out " + replay.string()).code, 0);
  const json one = read_json(replay / "summary.json");
  const json row = read_json(dir / "baselines" / "summary.json")["runs"][3];
  ASSERT_EQ(row["variant"], "ISM without filter, l2 = (1, 2, 3)");
  EXPECT_EQ(row["peak_torque"][0].get<double>(), one["peak_torque"][0].get<double>());
  EXPECT_EQ(row["peak_torque"][1].get<double>(), one["peak_torque"][1].get<double>());
  EXPECT_EQ(row["itae"][1].get<double>(), one["subsystems"][1]["itae"].get<double>());
  // The sampling sweep says where settling is lost for each of its four variants.
  EXPECT_EQ(read_json(dir / "sampling" / "summary.json")["settling_range"].size(), 4u);
  fs::remove_all(dir);
}

TEST(Studies, ThePipelineAtATinyBudgetWritesAReportWhoseStagesAgree) {
  const fs::path dir = temp_dir("studies_pipeline");
  fs::create_directories(dir);
  // The tuning study with a search of a fixed number of evaluations (not a time limit, so the
  // result does not depend on the machine's speed).
  std::string tuning = read_file(kStudies + "tuning/study.toml");
  tuning = std::regex_replace(tuning, std::regex("global_evaluations = [0-9]+"), "global_evaluations = 14");
  tuning = std::regex_replace(tuning, std::regex("local_algorithm = \"[a-z_]+\""), "local_algorithm = \"none\"");
  tuning = std::regex_replace(tuning, std::regex("rounds = [0-9]+"), "rounds = 1");
  tuning = std::regex_replace(tuning, std::regex("adversary_evaluations = [0-9]+"), "adversary_evaluations = 4");
  std::ofstream(dir / "tuning.toml") << tuning;
  std::ofstream(dir / "pipeline.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"tuning.toml\"\n"
                                       << "montecarlo = \"" << kStudies << "robustness/study.toml\"\n"
                                       << "tune_max_time = 600.0\nsamples = 12\n";
  const fs::path out = dir / "flagship";
  const Result r = run("pipeline " + (dir / "pipeline.toml").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (int stage = 1; stage <= 6; ++stage)  // progress names each stage
    EXPECT_NE(r.err.find("stage " + std::to_string(stage) + " of 6"), std::string::npos) << r.err;
  const json summary = read_json(out / "summary.json");
  // The tuned study verifies, and the report says what verify said.
  EXPECT_EQ(read_json(out / "verify_tuned" / "verify.json")["verdict"], "pass");
  EXPECT_EQ(summary["tuned"]["verdict"], "pass");
  EXPECT_EQ(summary["paper"]["verdict"], read_json(out / "verify" / "verify.json")["verdict"]);
  // The report's tuned gains are the tuner's.
  EXPECT_EQ(summary["tuned"]["gains"], read_json(out / "tune" / "tune.json")["best"]);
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
    EXPECT_EQ(std::stod(row[column("peak_tau1")]), one["peak_torque"][0].get<double>());
    EXPECT_EQ(std::stod(row[column("peak_tau2")]), one["peak_torque"][1].get<double>());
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
  EXPECT_EQ(summary["figures"].size(), 5u);
  // chaintune report redraws the same page from the folder.
  const std::string page = read_file(out / "report.html");
  fs::remove(out / "report.html");
  ASSERT_EQ(run("report " + out.string() + " -q").code, 0);
  EXPECT_EQ(read_file(out / "report.html"), page);
  // Nothing of the stages' working folder is left beside the output.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".flagship.pipeline"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Studies, ThePipelineRefusesBadInputBeforeWritingAnything) {
  const fs::path dir = temp_dir("studies_pipeline_bad");
  fs::create_directories(dir);
  std::ofstream(dir / "p.toml") << "[pipeline]\nverify = \"" << kPaper << "\"\ntune = \"" << kPaper
                                << "\"\nmontecarlo = \"" << kStudies << "robustness/study.toml\"\n";
  const Result r = run("pipeline " + (dir / "p.toml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("tune: expected a [tune] section"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
