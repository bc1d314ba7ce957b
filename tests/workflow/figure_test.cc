// The figure seam: workflows hand data-only figures to the renderer their caller gives
// (Hooks::figures). A recording renderer checks what a Monte Carlo report draws against the
// samples themselves; no_renderer() leaves a report with its tables and the reason; the gnuplot
// renderer draws real PNGs from figures whose text is hostile.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/cli_support.h"
#include "chaintune/io/study_file.h"
#include "chaintune/workflow/figure.h"
#include "chaintune/workflow/command_figures.h"
#include "chaintune/workflow/workflow.h"

namespace chaintune::workflow {
namespace {

namespace fs = std::filesystem;
using chaintune::testing::have_tool;

class Recorder final : public FigureRenderer {
 public:
  [[nodiscard]] std::string name() const override { return "recorder"; }
  [[nodiscard]] std::string unavailable() const override { return ""; }
  bool render(io::OutputSet& out, const std::vector<Figure>& figures) const override {
    drawn = figures;
    for (const Figure& f : figures) {  // a file in its place, as a renderer leaves one
      io::BufferedFile file(out.staging_path(f.file));
      file.buffer() = "figure";
      file.close();
    }
    return true;
  }
  mutable std::vector<Figure> drawn;
};

fs::path fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("chaintune_figure_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A short study with a Monte Carlo class of 24 samples over the initial error.
fs::path study(const fs::path& dir) {
  const fs::path p = dir / "study.toml";
  std::ofstream(p) << "[simulation]\nhorizon = 12.0\n"
                      "[controller.sub2]\nl = [1.0, 2.0, 3.0]\n"
                      "[montecarlo]\nsamples = 24\n"
                      "[montecarlo.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 0.5, hi = 4.0 }\n";
  return p;
}

const Figure& named(const std::vector<Figure>& figures, const std::string& file) {
  const auto it = std::find_if(figures.begin(), figures.end(), [&](const Figure& f) { return f.file == file; });
  if (it == figures.end()) throw std::runtime_error("no figure " + file);
  return *it;
}

TEST(Figures, AMonteCarloReportDrawsItsSamples) {
  const fs::path dir = fresh("mc");
  Recorder recorder;
  Hooks hooks;
  hooks.figures = &recorder;
  MonteCarloOptions o;
  o.common.study = study(dir).string();
  o.common.out = (dir / "out").string();
  o.common.out_given = true;
  o.common.quiet = true;
  const MonteCarloResult r = montecarlo(o, hooks);
  ASSERT_TRUE(r.complete);
  const std::vector<Figure>& f = recorder.drawn;
  std::vector<std::string> names;
  for (const Figure& x : f) names.push_back(x.file);
  EXPECT_EQ(names, (std::vector<std::string>{"settling_hist.png", "settling_ecdf.png", "settling_vs_parameters.png",
                                             "worst_run.png", "worst_path.png"}));
  long settled1 = 0;
  for (const auto& s : r.records) settled1 += s.settling1.has_value();
  ASSERT_GT(settled1, 0);
  // The histogram counts every settled sample of subsystem 1 once, in the bin its time falls in.
  const Series& bins = named(f, "settling_hist.png").panels[0].series[0];
  double counted = 0;
  for (double n : bins.y) counted += n;
  EXPECT_EQ(counted, static_cast<double>(settled1));
  for (const auto& s : r.records)
    if (s.settling1) {
      const double centre = 0.25 * (std::floor(*s.settling1 / 0.25) + 0.5);
      EXPECT_NE(std::find(bins.x.begin(), bins.x.end(), centre), bins.x.end()) << *s.settling1;
    }
  // The distribution of subsystem 1 rises to the settled share, in time order.
  const Series& ecdf = named(f, "settling_ecdf.png").panels[0].series[0];
  EXPECT_TRUE(std::is_sorted(ecdf.x.begin(), ecdf.x.end()));
  EXPECT_DOUBLE_EQ(ecdf.y.back(), static_cast<double>(settled1) / static_cast<double>(r.records.size()));
  // Every sample is one point against its drawn e1, at its settling time or at 1.05 T.
  const Panel& vs = named(f, "settling_vs_parameters.png").panels.at(0);
  EXPECT_EQ(vs.series[0].x.size() + vs.series[1].x.size(), r.records.size());
  for (double e1 : vs.series[0].x) EXPECT_TRUE(e1 >= 0.5 && e1 < 4.0) << e1;
  for (double y : vs.series[1].y) EXPECT_DOUBLE_EQ(y, 1.05 * 12.0);
  // The worst sample's run starts at its own initial error: |(e1, ut1)|_inf at t = 0.
  const sim::Study worst = io::load_study((dir / "out" / "worst" / "1.toml").string());
  const Series& z1 = named(f, "worst_run.png").panels[0].series[0];
  ASSERT_FALSE(z1.y.empty());
  EXPECT_EQ(z1.x.front(), 0.0);
  EXPECT_DOUBLE_EQ(z1.y.front(), std::max(std::fabs(worst.initial.e1), std::fabs(worst.initial.ut1)));
  // What was drawn is what the report shows.
  std::ifstream in(dir / "out" / "report.md");
  std::stringstream md;
  md << in.rdbuf();
  for (const std::string& n : names) EXPECT_NE(md.str().find(n), std::string::npos) << n;
}

TEST(Figures, NoRendererLeavesTheTablesAndSaysWhy) {
  const fs::path dir = fresh("none");
  Hooks hooks;
  hooks.figures = &no_renderer();
  MonteCarloOptions o;
  o.common.study = study(dir).string();
  o.common.out = (dir / "out").string();
  o.common.out_given = true;
  o.common.quiet = true;
  (void)montecarlo(o, hooks);
  std::ifstream in(dir / "out" / "report.md");
  std::stringstream md;
  md << in.rdbuf();
  EXPECT_NE(md.str().find("No figures: figures are off; the tables above are complete."), std::string::npos);
  EXPECT_NE(md.str().find("| subsystem1 |"), std::string::npos) << md.str().substr(0, 400);
  for (const auto& e : fs::recursive_directory_iterator(dir / "out")) EXPECT_NE(e.path().extension(), ".png") << e.path();
}

TEST(Figures, GnuplotDrawsHostileTextAsText) {
  REQUIRE_TOOL("gnuplot", "gnuplot-nox");
  const fs::path dir = fresh("gnuplot");
  const std::string hostile = "it's `touch " + (dir / "ran").string() + "`\nset output '/tmp/x' @m \\";
  Figure fig{.file = "f.png", .title = hostile, .rows = 2};
  fig.panels.push_back(Panel{.title = hostile, .xlabel = hostile, .ylabel = "|z|_{∞}", .log_y = true,
                             .series = {Series{.title = hostile, .x = {0, 1, 2}, .y = {0.0, 1.0, NAN}},
                                        level("band", 0, 2, 0.5, "#808080")},
                             .rules = {Rule{.at = 0.7, .colour = "#ff0000", .label = hostile}}});
  fig.panels.push_back(Panel{.title = "nothing", .series = {Series{.x = {1.0}, .y = {NAN}}}, .empty = "no sample"});
  io::OutputSet out((dir / "out").string());
  std::string why;
  const std::vector<std::string> drawn = draw_figures(&gnuplot_renderer(), out, {fig}, &why);
  out.commit();
  EXPECT_EQ(drawn, std::vector<std::string>{"f.png"}) << why;
  std::ifstream png(dir / "out" / "f.png", std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_FALSE(fs::exists(dir / "ran"));  // nothing in a title was run
  for (const auto& e : fs::directory_iterator(dir / "out")) EXPECT_EQ(e.path().filename(), "f.png");
}

}  // namespace
}  // namespace chaintune::workflow
