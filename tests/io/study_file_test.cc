// Strict study files: one test per class of bad input (message and location), --set
// overrides, and the resolved form round-tripping.

#include "chaintune/io/study_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "chaintune/control/gains.h"
#include "chaintune/control/lemma4.h"
#include "chaintune/core/error.h"
#include "chaintune/montecarlo/options.h"
#include "chaintune/sim/simulator.h"
#include "chaintune/tune/tuner.h"

namespace chaintune::io {
namespace {

const std::string kPaper = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/paper/study.toml";

// Expects InputError from loading `path` whose message contains every fragment.
void expect_error_in_file(const std::string& path, const std::vector<std::string>& fragments) {
  try {
    (void)load_study(path);
    FAIL() << "accepted: " << path;
  } catch (const InputError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << f;
  }
}

// Expects InputError whose message contains every fragment.
void expect_error(const std::string& text, std::vector<std::string> fragments,
                  const std::vector<std::string>& sets = {}, const std::string& base_dir = ".") {
  try {
    (void)parse_study(text, "s.toml", sets, base_dir);
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << f;
  }
}

TEST(StudyFile, PaperStudyLoadsWithTheStatedReading) {
  const sim::Study s = load_study(kPaper);
  EXPECT_EQ(s.gains.p(), 5);
  EXPECT_EQ(s.gains.q(), 7);
  EXPECT_NEAR(s.gains.k(), -2.0 / 7.0, 1e-15);
  EXPECT_FALSE(s.gains.beta_explicit(2));
  EXPECT_NEAR(s.gains.beta(2)[2], 3.0, 1e-14);
  EXPECT_EQ(s.gains.sub1.b, 2.2);
  EXPECT_EQ(s.initial.ut1, 6.0);
  EXPECT_EQ(s.target.type_name(), "sinusoid");
  EXPECT_EQ(s.d2.sup_abs(), 0.3);
}

TEST(StudyFile, EveryCommittedStudyLoads) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(CHAINTUNE_SOURCE_DIR) + "/studies")) {
    const auto file = entry.path() / "study.toml";
    if (!std::filesystem::exists(file)) continue;
    EXPECT_NO_THROW((void)load_study_file(file.string())) << file;
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(StudyFile, EmptyFileGivesTheDocumentedDefaults) {
  const sim::Study s = parse_study("", "empty.toml");
  const sim::Study d;
  EXPECT_EQ(s.simulation.horizon, d.simulation.horizon);
  EXPECT_EQ(s.simulation.control_period, d.simulation.control_period);
  EXPECT_EQ(s.metrics.tolerance, d.metrics.tolerance);
  EXPECT_EQ(s.gains.sub2.l, d.gains.sub2.l);
}

TEST(StudyFile, ResolvedFormRoundTrips) {
  const std::string variant =
      "[simulation]\nmode = \"continuous\"\nhorizon = 20\n"
      "[controller]\nlaw = \"ism\"\nk = -0.25\n[controller.sub2]\nbeta = [0.75, 1.4, 1.0]\n"
      "[disturbance.d1]\ntype = \"slope_limited\"\nswitch_times = [1.5, 3]\nrate = 0.4\n"
      "bound = 0.1\n[disturbance.d2]\ntype = \"noise\"\nseed = 9\n"
      "[target]\ntype = \"lane_change\"\n[actuator]\ntau_max = [5, inf]\n";
  for (const sim::Study& a : {load_study(kPaper), parse_study(variant, "variant.toml")}) {
    const std::string text = resolved_study_toml(a);
    const sim::Study b = parse_study(text, "resolved.toml");
    EXPECT_EQ(resolved_study_toml(b), text);
    EXPECT_EQ(b.gains.sub2.beta, a.gains.sub2.beta);
    EXPECT_EQ(b.law, a.law);
    const sim::RunSummary ra = sim::simulate(a), rb = sim::simulate(b);
    EXPECT_EQ(ra.sub[0].itae, rb.sub[0].itae);
    EXPECT_EQ(ra.sub[1].itae, rb.sub[1].itae);
  }
}

TEST(StudyFile, GainsChangedInCodeSurviveTheResolvedFileBitForBit) {
  // The tuner's path: vary k (given as p/q in the file) and any gain through the flat view,
  // write the study, load it back; the run must repeat exactly, with beta following (7).
  sim::Study a = load_study(kPaper);
  a.simulation.horizon = 10.0;
  control::set_gain(a.gains, "k", -0.2);
  control::set_gain(a.gains, "sub2.l2", 2.5);
  control::set_gain(a.gains, "sub1.delta", 1.7);
  const sim::Study b = parse_study(resolved_study_toml(a), "resolved.toml");
  EXPECT_FALSE(b.gains.has_pq());
  EXPECT_EQ(b.gains.k(), -0.2);
  EXPECT_EQ(b.gains.beta(2), control::Lemma4Chain::beta_from_relation(3, -0.2));
  for (const auto& p : control::gain_parameters(a.gains))
    EXPECT_EQ(control::get_gain(b.gains, p.name), p.value) << p.name;
  const sim::RunSummary ra = sim::simulate(a), rb = sim::simulate(b);
  EXPECT_EQ(ra.sub[0].itae, rb.sub[0].itae);
  EXPECT_EQ(ra.sub[1].itae, rb.sub[1].itae);
  EXPECT_EQ(ra.sub[1].torque_variation, rb.sub[1].torque_variation);
  EXPECT_EQ(ra.sub[1].settling_time, rb.sub[1].settling_time);
}

TEST(StudyFile, VerifySectionLoadsStrictlyAndRoundTrips) {
  const StudyFile f = load_study_file(kPaper);
  EXPECT_EQ(f.verify.sphere_points, 16);
  ASSERT_TRUE(f.verify.printed.alpha.has_value());
  EXPECT_EQ(*f.verify.printed.alpha, 1.0);
  EXPECT_EQ(f.verify.printed.sub2.beta.size(), 3u);
  const StudyFile g = parse_study_file(resolved_study_toml(f), "resolved.toml");
  EXPECT_EQ(resolved_study_toml(g), resolved_study_toml(f));
  expect_error("[verify]\nsphere_point = 3\n", {"s.toml:2: verify.sphere_point", "unknown key"});
  expect_error("[verify]\ndilations = [1]\n", {"verify.dilations: expected two or more dilations"});
  expect_error("[verify]\ninitial_half_width = [1, 1, 1, 1, -1]\n", {"verify.initial_half_width", "entry 4 = -1"});
  expect_error("[verify]\ndisturbance_extremes = 1\n", {"expected true or false, got 1"});
}

TEST(StudyFile, SetOverridesAValueWithTheSameValidation) {
  const sim::Study s = load_study(kPaper, {"controller.sub2.l=[1, 2, 3]", "simulation.mode=continuous"});
  EXPECT_EQ(s.gains.sub2.l, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(s.simulation.mode, sim::Mode::kContinuous);
  try {
    (void)load_study(kPaper, {"controller.sub1.b=-1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--set:1: controller.sub1.b: expected a finite number > 0, got -1");
  }
}

// One element of an array, in one convention for every array (key[i], 0-based), and a gain's
// entry by its flat name (l_i 1-based, beta_i 0-based, as in the paper and [tune.free]).
TEST(StudyFile, SetOverridesOneElementOfAnArray) {
  const sim::Study paper = load_study(kPaper);
  sim::Study s = load_study(kPaper, {"controller.sub2.l1=2.0"});
  EXPECT_EQ(s.gains.sub2.l, (std::vector<double>{2.0, 1.0, 1.0}));
  EXPECT_EQ(s.gains.sub1.l, paper.gains.sub1.l);
  s = load_study(kPaper, {"controller.sub2.l[2]=3.5", "target.omega[1]=0.25"});
  EXPECT_EQ(s.gains.sub2.l, (std::vector<double>{1.0, 1.0, 3.5}));
  EXPECT_EQ(std::get<model::SinusoidTarget>(s.target.variant()).omega[1], 0.25);
  // The two spellings agree, and an element of a default array (not in the file) starts from
  // the default: a file without [controller] has the paper's l = [1, 1, 1].
  EXPECT_EQ(load_study(kPaper, {"controller.sub1.l2=4"}).gains.sub1.l, load_study(kPaper, {"controller.sub1.l[1]=4"}).gains.sub1.l);
  EXPECT_EQ(parse_study("", "s.toml", {"controller.sub2.l3=2.5"}).gains.sub2.l, (std::vector<double>{1.0, 1.0, 2.5}));
  EXPECT_EQ(parse_study("", "s.toml", {"actuator.tau_max[1]=7"}).tau_max[1], 7.0);
  // An element is checked as the whole array is.
  expect_error("", {"--set:1: controller.sub2.l: expected an array of 3 of finite numbers > 0", "entry 0 = -1"},
               {"controller.sub2.l1=-1"});
  expect_error("", {"--set:1: controller.sub1.l[2]: expected an index below 2 (controller.sub1.l has 2 entries), got 2"},
               {"controller.sub1.l[2]=1"});
  expect_error("", {"--set:1: controller.sub1.l[x]: expected an index of whole-number digits"}, {"controller.sub1.l[x]=1"});
  // beta follows (7) unless given: there is no array to index until it is.
  expect_error("", {"--set:1: controller.sub1.beta0: expected an array in the study to index, got nothing"},
               {"controller.sub1.beta0=0.8"});
  EXPECT_EQ(*parse_study("", "s.toml", {"controller.sub1.beta=[0.7, 1.0]", "controller.sub1.beta0=0.8"}).gains.sub1.beta,
            (std::vector<double>{0.8, 1.0}));
}

// A study's target or disturbance changes type: the old type's keys go with it.
TEST(StudyFile, SettingATypeDropsTheOldTypesKeys) {
  const sim::Study s = load_study(kPaper, {"target.type=lane_change", "disturbance.d2.type=constant"});
  EXPECT_EQ(s.target.type_name(), "lane_change");
  EXPECT_EQ(s.d2.type_name(), "constant");
  EXPECT_EQ(s.f1_margin, load_study(kPaper).f1_margin);  // a key of every type stays
  // The same type keeps its keys; the new type's keys may follow.
  EXPECT_EQ(std::get<model::SinusoidTarget>(load_study(kPaper, {"target.type=sinusoid"}).target.variant()).omega[1], 0.3);
  const sim::Study t = load_study(kPaper, {"disturbance.d1.type=constant", "disturbance.d1.value=0.2"});
  EXPECT_EQ(t.d1.sup_abs(), 0.2);
  // A file's keys of the default type (no `type` written) are the default type's.
  EXPECT_EQ(parse_study("[target]\nvelocity = [1.0, 0.5]\n", "s.toml", {"target.type=lane_change"}).target.type_name(),
            "lane_change");
}

// Quoted keys in a path reach a vary entry; a table value replaces the table there whole.
TEST(StudyFile, SetTakesQuotedKeysAndReplacesATableWhole) {
  const std::string robustness = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robustness/study.toml";
  const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
  const auto varied = [](const StudyFile& f, const std::string& key) {
    for (const montecarlo::Varied& v : f.montecarlo->vary)
      if (v.key == key) return v.dist;
    ADD_FAILURE() << key << " not varied";
    return montecarlo::Distribution{};
  };
  StudyFile f = load_study_file(robustness, {"montecarlo.vary.\"initial.e1\".hi=3.5"});
  EXPECT_EQ(varied(f, "initial.e1").b, 3.5);
  EXPECT_EQ(varied(f, "initial.e1").a, 2.0);
  f = load_study_file(robustness, {"montecarlo.vary.\"initial.e1\"={ dist = \"normal\", mean = 2.5, std = 0.1 }"});
  EXPECT_EQ(varied(f, "initial.e1").kind, montecarlo::Kind::kNormal);  // no lo, hi left of the uniform
  EXPECT_EQ(varied(f, "initial.e1").b, 0.1);
  const std::size_t count = load_study_file(robustness).montecarlo->vary.size();
  EXPECT_EQ(f.montecarlo->vary.size(), count);
  f = load_study_file(tuning, {"tune.free={ k = [-0.3, -0.1], sub2.l1 = [0.5, 5.0] }"});
  ASSERT_EQ(f.tune->free.size(), 2u);
  EXPECT_EQ(f.tune->free[0].name, "k");
  EXPECT_EQ(f.tune->free[1].name, "sub2.l1");
  EXPECT_EQ(f.tune->free[1].hi, 5.0);
  // A table replaced by a table; a table is not replaced by a number, nor a number walked into.
  EXPECT_EQ(load_study(robustness, {"simulation={ horizon = 3.0, control_period = 0.001 }"}).simulation.horizon, 3.0);
  expect_error("", {"--set:1: simulation.horizon.x: expected a table on the way to the key, got 3"},
               {"simulation={ horizon = 3.0 }", "simulation.horizon.x=1"});
  expect_error("[simulation]\nhorizon = 3.0\n", {"--set:1: simulation: expected a key that holds a value, not a table"},
               {"simulation=3"});
}

// Edge cases of a type change: a type the file leaves to its default, keys two types share, a quoted key
// with brackets, one number standing for a whole array, a drawn k on a study given p, q, and
// flat names with a sign or a leading zero.
TEST(StudyFile, OverridesKeepWhatTheyDoNotChange) {
  // The same type as the default the file leaves unwritten: its keys stay.
  EXPECT_EQ(std::get<model::ConstantVelocityTarget>(
                parse_study("[target]\nvelocity = [2.0, 0.0]\n", "s.toml", {"target.type=constant_velocity"}).target.variant())
                .velocity[0],
            2.0);
  // A key both types have stays, whichever override comes first.
  const auto x0 = [](const sim::Study& s) { return std::get<model::LaneChangeTarget>(s.target.variant()).x0[0]; };
  EXPECT_EQ(x0(load_study(kPaper, {"target.x0=[1.0, 0.0]", "target.type=lane_change"})), 1.0);
  EXPECT_EQ(x0(load_study(kPaper, {"target.type=lane_change", "target.x0=[1.0, 0.0]"})), 1.0);
  // A quoted key may hold brackets.
  const std::string robust = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml";
  const StudyFile f = load_study_file(robust, {"montecarlo.vary.\"actuator.tau_max[0]\".hi=9.0"});
  bool found = false;
  for (const montecarlo::Varied& v : f.montecarlo->vary)
    if (v.key == "actuator.tau_max[0]") found = v.dist.b == 9.0;
  EXPECT_TRUE(found);
  // One number for every entry: an element starts from the array it stands for.
  EXPECT_EQ(parse_study("[actuator]\ntau_max = 6.0\n", "s.toml", {"actuator.tau_max[1]=3.0"}).tau_max,
            (std::array<double, 2>{6.0, 3.0}));
  const StudyTemplate scalar = StudyTemplate::parse("[actuator]\ntau_max = 6.0\n", "s.toml", {}, ".");
  EXPECT_EQ(scalar.with({"actuator.tau_max[0]"}, {5.0}).study.tau_max, (std::array<double, 2>{5.0, 6.0}));
  // A drawn k replaces the file's p, q, as --set controller.k does.
  const sim::Study k = StudyTemplate::load(kPaper).with({"controller.k"}, {-0.2}).study;
  EXPECT_EQ(k.gains.k(), -0.2);
  EXPECT_FALSE(k.gains.has_pq());
  // Flat names are plain: no sign, no leading zero.
  expect_error("", {"controller.sub1.l01", "unknown key"}, {"controller.sub1.l01=2.0"});
  control::Theorem5Gains g = control::Theorem5Gains::paper();
  g.sub1.beta = std::vector<double>{0.7, 1.0};
  EXPECT_THROW(control::set_gain(g, "sub1.beta-0", 1.0), InputError);
  EXPECT_THROW(control::set_gain(g, "sub1.beta+1", 1.0), InputError);
  EXPECT_NO_THROW(control::set_gain(g, "sub1.beta1", 1.1));
}

TEST(StudyFile, SettingKReplacesPAndQAndTheOtherWayRound) {
  // The paper study gives p = 5, q = 7; --set controller.k replaces them (one quantity).
  const sim::Study s = load_study(kPaper, {"controller.k=-0.2"});
  EXPECT_EQ(s.gains.k(), -0.2);
  EXPECT_FALSE(s.gains.has_pq());
  const sim::Study t = parse_study("[controller]\nk = -0.2\n", "s.toml", {"controller.p=3", "controller.q=5"});
  EXPECT_DOUBLE_EQ(t.gains.k(), -0.4);
  EXPECT_EQ(t.gains.p(), 3);
  expect_error("[controller]\nk = -0.2\np = 5\nq = 7\n", {"either k or p, q"});  // in one file: an error
}

TEST(StudyFile, ControllerLawNamesTheTheorem5LawOrTheBaseline) {
  EXPECT_EQ(parse_study("", "s.toml").law, control::Law::kTheorem5);
  EXPECT_EQ(parse_study("[controller]\nlaw = \"ism\"\n", "s.toml").law, control::Law::kIntegralSlidingMode);
  expect_error("[controller]\nlaw = \"pid\"\n", {"s.toml:2: controller.law", "\"theorem5\"", "\"ism\""});
}

TEST(StudyFile, ScalarTauMaxAppliesToBothChannels) {
  const sim::Study s = parse_study("[actuator]\ntau_max = 2.5\n", "s.toml");
  EXPECT_EQ(s.tau_max[0], 2.5);
  EXPECT_EQ(s.tau_max[1], 2.5);
  expect_error("[actuator]\ntau_max = -1\n", {"s.toml:2: actuator.tau_max: expected a number > 0, got -1"});
}

TEST(StudyFile, UnknownKeyIsAnError) {
  expect_error("[simulation]\nhorizon = 10\ncontrol_perod = 0.001\n",
               {"s.toml:3: simulation.control_perod: expected a known key", "unknown key"});
  expect_error("[controler]\nk = -0.2\n", {"s.toml:1: controler:"});
  expect_error("", {"--set:1: metrics.tolerence"}, {"metrics.tolerence=0.1"});
  // A key of another target type is unknown for this one.
  expect_error("[target]\ntype = \"constant_velocity\"\namplitude = [1, 1]\n",
               {"s.toml:3: target.amplitude"});
}

TEST(StudyFile, EveryDisturbanceAndTargetTypeRoundTripsWithItsDefaults) {
  // The resolved file of each type, with nothing but the type given, must load again and give
  // the same resolved text (and so the same study).
  const std::vector<std::string> disturbances = {"none", "constant", "sine", "slope_limited",
                                                 "noise"};
  for (const auto& type : disturbances) {
    for (const char* slot : {"d1", "d2"}) {
      const std::string text = std::string("[disturbance.") + slot + "]\ntype = \"" + type + "\"\n";
      const sim::Study a = parse_study(text, "s.toml");
      std::string resolved;
      ASSERT_NO_THROW(resolved = resolved_study_toml(a)) << type;
      sim::Study b;
      ASSERT_NO_THROW(b = parse_study(resolved, "resolved.toml")) << type << "\n" << resolved;
      EXPECT_EQ(resolved_study_toml(b), resolved) << type;
    }
  }
  // multisine has no default amplitudes; give the one required key.
  const sim::Study m = parse_study("[disturbance.d1]\ntype = \"multisine\"\namplitude = [0.1]\n", "s.toml");
  EXPECT_EQ(resolved_study_toml(parse_study(resolved_study_toml(m), "r.toml")), resolved_study_toml(m));
  for (const char* type : {"constant_velocity", "sinusoid", "lane_change"}) {
    const sim::Study a = parse_study(std::string("[target]\ntype = \"") + type + "\"\n", "s.toml");
    const std::string resolved = resolved_study_toml(a);
    sim::Study b;
    ASSERT_NO_THROW(b = parse_study(resolved, "resolved.toml")) << type;
    EXPECT_EQ(resolved_study_toml(b), resolved) << type;
  }
}

TEST(StudyFile, NoiseOnD1AndD2WithTheDefaultSeedIsTwoSignals) {
  const sim::Study s = parse_study(
      "[disturbance.d1]\ntype = \"noise\"\n[disturbance.d2]\ntype = \"noise\"\n", "s.toml");
  EXPECT_NE(s.d1.value(1.234), s.d2.value(1.234));
  EXPECT_EQ(s.d1.sup_abs(), s.d2.sup_abs());
}

TEST(StudyFile, CountsThatWouldOverflowAndRunsThatNeverEndAreRefused) {
  expect_error("[simulation]\nhorizon = 1e16\n",
               {"s.toml:2: simulation.horizon: expected at most 1e+08 control periods"});
  expect_error("[simulation]\nintegrator = \"dopri5\"\nabs_tol = 1e-300\n",
               {"s.toml:3: simulation.abs_tol: expected a finite number >= 1e-14, got 1e-300"});
  expect_error("[simulation]\nintegrator = \"rk78\"\nmax_step = 1e-300\n",
               {"simulation.max_step: expected at most 1e+09 integrator steps"});
  expect_error("[simulation]\nsubsteps = 10000\nhorizon = 400\n",
               {"simulation.substeps: expected at most 1e+09 integrator steps"});
  expect_error("[verify]\ndilations = [1, 2, 1]\n",
               {"s.toml:2: verify.dilations: expected distinct dilations", "1 twice"});
  expect_error("[verify]\nprobe_step = 1e-12\n", {"verify.probe_step: expected at most"});
  // A knot spacing so small that the span count would overflow is refused as a float.
  const auto dir = std::filesystem::temp_directory_path() / "chaintune_io_knots";
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "t.csv");
    csv << "t,x1r,x2r\n";
    for (int i = 0; i <= 100; ++i) csv << i * 0.5 << "," << i * 0.5 << ",0\n";
  }
  expect_error("[target]\ntype = \"csv\"\nfile = \"t.csv\"\nknot_spacing = 1e-300\n",
               {"target.file / target.knot_spacing: expected no more spline coefficients than samples"},
               {}, dir.string());
  std::filesystem::remove_all(dir);
}

TEST(StudyFile, AFloatWhereAnIntegerBelongsIsCalledAFloat) {
  expect_error("[simulation]\nsubsteps = 1.0\n",
               {"s.toml:2: simulation.substeps: expected an integer in [1, 10000], got the float 1.0"});
}

TEST(StudyFile, ATemplateSetsOneElementOfADefaultArray) {
  const StudyTemplate t = StudyTemplate::load(kPaper);
  EXPECT_EQ(t.with({"controller.sub2.l1", "target.omega[0]"}, {2.5, 0.75}).study.gains.sub2.l,
            (std::vector<double>{2.5, 1.0, 1.0}));
  const StudyTemplate bare = StudyTemplate::load(kPaper, {"controller.sub2.l=[1.0, 1.0, 1.0]"});
  EXPECT_EQ(bare.with({"controller.sub2.l[2]"}, {4.0}).study.gains.sub2.l, (std::vector<double>{1.0, 1.0, 4.0}));
  // One quantity under two spellings is varied once.
  expect_error("[montecarlo.vary]\n\"controller.sub2.l1\" = { dist = \"uniform\", lo = 1.0, hi = 2.0 }\n"
               "\"controller.sub2.l[0]\" = { dist = \"uniform\", lo = 1.0, hi = 2.0 }\n",
               {"each quantity varied once"});
}

TEST(StudyFile, SetTakesOneValueAndBlamesItselfForWhatItBrings) {
  // A newline and a table header ride along with the value: refused, not silently dropped.
  expect_error("", {"--set:1: simulation.horizon: expected one TOML value"},
               {"simulation.horizon=2\n[controller]\nk = -0.1"});
  expect_error("", {"--set:1: simulation.horizon: expected one TOML value"},
               {"simulation.horizon=2\nfoo = 3"});
  // An unknown key inside a table that --set created is the override's, with its line.
  expect_error("", {"--set:1: nosuch:", "unknown key 'nosuch'"}, {"nosuch.key=1"});
  expect_error("", {"--set:1: simulation.nosuch", "unknown key"}, {"simulation.nosuch=1"});
  expect_error("", {"--set:1: horizon: expected key.path=value"}, {"horizon"});
  expect_error("", {"--set:1: expected a dotted key path", "got ''"}, {"=3"});
  expect_error("", {"--set:1: simulation..horizon: expected a dotted key path"},
               {"simulation..horizon=3"});
  // A bare word is a string; anything else that is not one TOML value is refused.
  EXPECT_EQ(load_study(kPaper, {"simulation.integrator=dopri5"}).simulation.integrator,
            sim::Integrator::kDopri5);
  expect_error("", {"--set:1: simulation.integrator: expected one TOML value"},
               {"simulation.integrator=rk4\" x"});
}

TEST(StudyFile, MessagesStayOnOneLine) {
  try {
    (void)load_study(kPaper, {"simulation.mode=\"fast\\n\\u001b[31m\""});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
    EXPECT_NE(m.find("\\n"), std::string::npos) << m;
    EXPECT_NE(m.find("\\u001b"), std::string::npos) << m;
  }
}

TEST(StudyFile, AFolderIsNotAStudyAndCsvFilesMayStartWithAByteOrderMark) {
  const auto dir = std::filesystem::temp_directory_path() / "chaintune_io_folder";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "traj.csv");
  expect_error_in_file(dir.string(), {": STUDY: expected a study file (TOML), got a folder"});
  std::ofstream(dir / "s.toml") << "[target]\ntype = \"csv\"\nfile = \"traj.csv\"\n";
  expect_error_in_file((dir / "s.toml").string(), {"traj.csv: target.file: expected a readable CSV", "got a folder"});
  std::filesystem::remove_all(dir / "traj.csv");
  {
    std::ofstream csv(dir / "traj.csv");
    csv << "\xEF\xBB\xBFt,x1r,x2r\n";
    for (int i = 0; i <= 100; ++i) csv << i * 0.5 << "," << i * 0.5 << ",0\n";
  }
  std::ofstream(dir / "s.toml") << "[simulation]\nhorizon = 40\n[target]\ntype = \"csv\"\nfile = \"traj.csv\"\n";
  EXPECT_NO_THROW((void)load_study((dir / "s.toml").string()));
  std::filesystem::remove_all(dir);
}

TEST(StudyFile, TuneSectionLoadsStrictlyAndRoundTrips) {
  const std::string tuning = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/tuning/study.toml";
  const StudyFile f = load_study_file(tuning);
  ASSERT_TRUE(f.tune.has_value());
  EXPECT_EQ(f.tune->free.size(), 6u);
  EXPECT_EQ(f.tune->free[1].name, "sub1.l1");
  EXPECT_TRUE(f.tune->free[1].log_scale);
  EXPECT_FALSE(f.tune->free[0].log_scale);  // k
  EXPECT_EQ(f.tune->adversary.bound[1], 0.3);
  const StudyFile g = parse_study_file(resolved_study_toml(f), "resolved.toml");
  ASSERT_TRUE(g.tune.has_value());
  EXPECT_EQ(resolved_study_toml(g), resolved_study_toml(f));
  EXPECT_FALSE(load_study_file(kPaper).tune.has_value());
}

TEST(StudyFile, BadTuneSectionsNameTheKey) {
  expect_error("[tune]\nrounds = 2\n", {"s.toml:1: tune.free: expected at least one free gain"});
  expect_error("[tune.free]\nsub2.l4 = [1, 2]\n",
               {"s.toml:2: tune.free.sub2.l4: expected a gain of the study", "unknown gain 'sub2.l4'"});
  expect_error("[tune.free]\nsub1.beta0 = [0.5, 1]\n", {"tune.free.sub1.beta0", "beta only when given explicitly"});
  expect_error("[tune.free]\nsub2.l1 = [3, 1]\n",
               {"s.toml:2: tune.free.sub2.l1: expected bounds [lo, hi] with lo < hi", "got [3, 1]"});
  expect_error("[tune.free]\nsub2.l1 = [0, 1]\n", {"tune.free.sub2.l1: expected bounds", "each a finite number > 0, got [0, 1]"});
  expect_error("[tune.free]\nk = [-0.6, -0.1]\n", {"tune.free.k: expected bounds"});
  expect_error("[tune]\nglobal_algorithm = \"annealing\"\n[tune.free]\nk = [-0.3, -0.1]\n",
               {"tune.global_algorithm: expected one of \"direct_l\""});
  expect_error("[tune.free]\nk = [-0.3, -0.1]\n[tune.adversary]\nbound = [0.1, -1]\n",
               {"tune.adversary.bound", "entry 1 = -1"});
  expect_error("[tune.free]\nk = [-0.3, -0.1]\nsub1 = 3\n", {"tune.free.sub1"});
}

TEST(StudyFile, TuneSampledDrawsItsOwnStreamOfTheClassAndRoundTrips) {
  const std::string robust = std::string(CHAINTUNE_SOURCE_DIR) + "/studies/robust_tuning/study.toml";
  const StudyTemplate t = StudyTemplate::load(robust);
  const StudyFile& f = t.nominal();
  ASSERT_TRUE(f.tune && f.montecarlo);
  EXPECT_EQ(f.tune->sampled_samples, 256);
  EXPECT_EQ(f.tune->objective, tune::Objective::kCvar);
  EXPECT_TRUE(f.tune_sampled_vary.empty());  // the [montecarlo] class
  // The resolved form keeps [tune.sampled] and the [montecarlo] class it draws from.
  const StudyFile g = parse_study_file(resolved_study_toml(f), "resolved.toml");
  ASSERT_TRUE(g.tune && g.montecarlo);
  EXPECT_EQ(g.tune->sampled_samples, 256);
  EXPECT_EQ(g.montecarlo->vary.size(), f.montecarlo->vary.size());
  EXPECT_EQ(resolved_study_toml(g), resolved_study_toml(f));
  // Its own vary table.
  const StudyFile own = parse_study_file(
      "[tune]\nobjective = \"quantile\"\nrisk_level = 0.5\n[tune.free]\nk = [-0.3, -0.1]\n[tune.sampled]\nsamples = 3\n"
      "[tune.sampled.vary]\n\"initial.e1\" = { dist = \"uniform\", lo = 2.0, hi = 3.0 }\n",
      "s.toml");
  ASSERT_EQ(own.tune_sampled_vary.size(), 1u);
  EXPECT_EQ(own.tune_sampled_vary[0].key, "initial.e1");
  EXPECT_EQ(own.tune->objective, tune::Objective::kQuantile);
  EXPECT_EQ(parse_study_file(resolved_study_toml(own), "r.toml").tune_sampled_vary.size(), 1u);
}

TEST(StudyFile, BadTuneSampledSectionsNameTheKey) {
  expect_error("[tune]\nobjective = \"mean\"\n[tune.free]\nk = [-0.3, -0.1]\n",
               {"tune.objective: expected one of \"worst\", \"quantile\", \"cvar\""});
  expect_error("[tune]\nrisk_level = 1.0\n[tune.free]\nk = [-0.3, -0.1]\n", {"tune.risk_level"});
  expect_error("[tune]\ncensored_value = -1\n[tune.free]\nk = [-0.3, -0.1]\n", {"tune.censored_value"});
  expect_error("[tune.free]\nk = [-0.3, -0.1]\n[tune.sampled]\nsamples = 4\n",
               {"tune: expected a class to draw tune.sampled.samples from"});
  expect_error("[tune.free]\nk = [-0.3, -0.1]\n[tune.sampled]\nsample = 4\n", {"tune.sampled.sample"});
}

TEST(StudyFile, WrongTypeIsAnError) {
  expect_error("[simulation]\nhorizon = \"long\"\n",
               {"s.toml:2: simulation.horizon: expected a finite number > 0, got \"long\""});
  expect_error("[controller.sub1]\nl = 1.0\n", {"controller.sub1.l: expected an array of 2"});
  expect_error("simulation = 3\n", {"simulation: expected a table, got 3"});
}

TEST(StudyFile, OutOfRangeValueIsAnError) {
  expect_error("[simulation]\ncontrol_period = 0\n",
               {"s.toml:2: simulation.control_period: expected a finite number > 0, got 0"});
  expect_error("[metrics]\nresidual_window = 1.5\n", {"expected a finite number in (0, 1], got 1.5"});
  expect_error("[simulation]\nmode = \"fast\"\n",
               {"expected one of \"sampled\", \"continuous\", got \"fast\""});
  expect_error("[simulation]\nhorizon = 1.0005\n", {"simulation.horizon: expected a whole number"});
  expect_error("[simulation]\nmode = \"continuous\"\nsign_estimate = \"remark7\"\n",
               {"simulation.sign_estimate: expected \"oracle\" with mode = \"continuous\""});
}

TEST(StudyFile, KOutsideItsRangeIsAnError) {
  expect_error("[controller]\nk = 0.1\n", {"s.toml:2: controller.k: expected a finite number in (-0.5, 0], got 0.1"});
  expect_error("[controller]\nk = -1\n", {"got -1"});
  // One domain (degree_fields()' k, Theorem5Gains::k_domain()): the same words from validate()
  // in code, from the tuner's free k, and for a p/q whose k leaves it (placed at p).
  const std::string words = "controller.k: expected a finite number in (-0.5, 0], got 0.1";
  control::Theorem5Gains g = control::Theorem5Gains::paper();
  g.set_k(0.1);
  EXPECT_THROW(
      try { g.validate(); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        throw;
      },
      InputError);
  EXPECT_THROW(
      try { control::set_gain(g, "k", -0.6); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("k: expected a finite number in (-0.5, 0], got -0.6"), std::string::npos)
            << e.what();
        throw;
      },
      InputError);
  EXPECT_THROW(
      try { control::set_degree(g, {0.2, std::nullopt, std::nullopt}); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("controller.k: expected a finite number in (-0.5, 0], got 0.2"),
                  std::string::npos)
            << e.what();
        throw;
      },
      InputError);
  expect_error("[controller]\np = 1\nq = 3\n",
               {"s.toml:2: controller.p: expected p, q such that k = p/q - 1 is a finite number in (-0.5, 0], got 1/3 - 1 = -0.6666666666666667"});
  expect_error("[controller]\nk = -0.6\n", {"s.toml:2: controller.k: expected a finite number in (-0.5, 0], got -0.6"});
  expect_error("[controller]\nk = -0.2\np = 5\nq = 7\n", {"s.toml:2: controller.k: expected either k or p, q"});
  // The edges: k = 0 (p = q) is the linear limit, inside.
  EXPECT_NO_THROW(control::set_degree(g, {std::nullopt, 7, 7}));
  EXPECT_EQ(g.k(), 0.0);
}

// The degree's spelling round-trips: a file's p, q stay p, q; a k stays k.
TEST(StudyFile, DegreeKeysKeepTheirSpelling) {
  control::Theorem5Gains g = control::Theorem5Gains::paper();
  control::DegreeKeys d = control::degree_keys(g);
  EXPECT_FALSE(d.k);
  EXPECT_EQ(d.p, 5);
  EXPECT_EQ(d.q, 7);
  g.set_k(-0.25);
  d = control::degree_keys(g);
  EXPECT_EQ(d.k, -0.25);
  EXPECT_FALSE(d.p || d.q);
  const sim::Study s = parse_study("[controller]\np = 3\nq = 5\n", "s.toml", {}, ".");
  EXPECT_EQ(s.gains.p(), 3);
  EXPECT_DOUBLE_EQ(s.gains.k(), 3.0 / 5.0 - 1.0);
}

TEST(StudyFile, NonPositiveGainIsAnError) {
  expect_error("[controller.sub2]\nl = [1, 0, 1]\n",
               {"s.toml:2: controller.sub2.l: expected an array of 3 of finite numbers > 0",
                "entry 1 = 0"});
  expect_error("[controller.sub1]\ndelta = -0.5\n", {"controller.sub1.delta", "got -0.5"});
  expect_error("[controller.sub1]\nbeta = [1, 0]\n", {"controller.sub1.beta"});
}

TEST(StudyFile, EvenPOrQIsAnError) {
  expect_error("[controller]\np = 4\nq = 7\n",
               {"s.toml:2: controller.p: expected an odd integer in [1, 1000001], got 4"});
  expect_error("[controller]\np = 5\nq = 8\n", {"s.toml:3: controller.q: expected an odd integer in [1, 1000001], got 8"});
  expect_error("[controller]\np = 0\nq = 7\n", {"controller.p: expected an odd integer in [1, 1000001], got 0"});
  expect_error("[controller]\np = 5.0\nq = 7\n", {"controller.p: expected an odd integer in [1, 1000001], got the float 5.0"});
  expect_error("[controller]\np = 9\nq = 7\n", {"controller.p: expected p <= q"});
  expect_error("[controller]\np = 5\n", {"controller.q: expected p and q together"});
}

TEST(StudyFile, NanIsAnError) {
  expect_error("[initial]\ne1 = nan\n", {"s.toml:2: initial.e1: expected a finite number, got nan"});
  expect_error("[actuator]\ntau_max = [nan, 1]\n", {"actuator.tau_max", "entry 0 = nan"});
}

TEST(StudyFile, TargetWhoseF1CrossesZeroIsAnError) {
  expect_error("[target]\ntype = \"sinusoid\"\nc = [0.5, 0]\namplitude = [1.0, 0]\n",
               {"s.toml:2: target.type: expected |f1| > f1_margin = 0.05", "got |f1| = "});
  expect_error("[target]\ntype = \"constant_velocity\"\nvelocity = [0, 1]\n", {"got |f1| = 0 at t = 0 s"});
}

TEST(StudyFile, MissingOrBrokenFilesAreErrors) {
  try {
    (void)load_study("/nonexistent/study.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/study.toml: cannot read"), std::string::npos);
  }
  expect_error("[simulation\nhorizon = 1\n", {"s.toml:1: invalid TOML"});
  expect_error("[target]\ntype = \"csv\"\n", {"target.file: expected a CSV file path (relative to the study), got none"});
  expect_error("[target]\ntype = \"csv\"\nfile = \"no_such.csv\"\n",
               {"no_such.csv", "target.file", "no such file"});
}

TEST(StudyFile, CsvTargetResolvesRelativeToTheStudyAndMustCoverTheHorizon) {
  const auto dir = std::filesystem::temp_directory_path() / "chaintune_io_csv";
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "traj.csv");
    csv << "t,x1r,x2r\n";
    for (int i = 0; i <= 100; ++i) csv << i * 0.1 << "," << i * 0.1 << ",0\n";
    std::ofstream(dir / "study.toml") << "[simulation]\nhorizon = 10\n[target]\ntype = \"csv\"\n"
                                         "file = \"traj.csv\"\n";
    std::ofstream(dir / "long.toml") << "[simulation]\nhorizon = 20\n[target]\ntype = \"csv\"\n"
                                        "file = \"traj.csv\"\n";
  }
  const sim::Study s = load_study((dir / "study.toml").string());
  EXPECT_NEAR(s.target.eval(5.0).f1, 1.0, 1e-9);
  try {
    (void)load_study((dir / "long.toml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected samples covering [0, 20] s, got [0, 10] s"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(StudyFile, TheDwellIsSecondsOrAPercentageOfTheHorizonAndRoundTrips) {
  const std::string base = "[simulation]\nhorizon = 20\n";
  const sim::Study seconds = parse_study(base + "[metrics]\ndwell = 4\n", "s.toml");
  EXPECT_EQ(seconds.metrics.dwell(20.0), 4.0);
  const sim::Study percent = parse_study(base + "[metrics]\ndwell = \"25%\"\n", "s.toml");
  EXPECT_EQ(percent.metrics.dwell(20.0), 5.0);
  const sim::Study none = parse_study(base, "s.toml");
  EXPECT_DOUBLE_EQ(none.metrics.dwell(20.0), 0.1 * 20.0) << "the default: the residual window";
  for (const sim::Study* s : {&seconds, &percent, &none}) {
    const sim::Study again = parse_study(resolved_study_toml(*s), "resolved.toml");
    EXPECT_EQ(again.metrics.dwell(20.0), s->metrics.dwell(20.0));
    EXPECT_EQ(resolved_study_toml(again), resolved_study_toml(*s));
  }
  expect_error(base + "[metrics]\ndwell = \"0%\"\n", {"s.toml:4: metrics.dwell: expected"});
  expect_error(base + "[metrics]\ndwell = \"x%\"\n", {"s.toml:4: metrics.dwell: expected"});
  // Longer than the horizon: the loader at the line and sim::validate in code, one rule
  // (sim::check_dwell) and the same words; a percentage's domain likewise from the field list.
  const std::string longer = "metrics.dwell: expected at most the horizon 20 s, got 25";
  expect_error(base + "[metrics]\ndwell = 25\n", {"s.toml:4: " + longer});
  sim::Study s = seconds;
  s.metrics.dwell_seconds = 25.0;
  EXPECT_THROW(
      try { sim::validate(s); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(longer), std::string::npos) << e.what();
        throw;
      },
      InputError);
  s.metrics.dwell_seconds.reset();
  s.metrics.dwell_fraction = 0.0;
  EXPECT_THROW(
      try { sim::validate(s); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("metrics.dwell: expected a number of seconds > 0, or a percentage of the "
                                             "horizon in (0, 100]"),
                  std::string::npos)
            << e.what();
        throw;
      },
      InputError);
}

}  // namespace
}  // namespace chaintune::io

namespace chaintune::io {
namespace {

TEST(StudyFile, TheLoaderAndTheTunerHoldFreeGainsToOneRule) {
  // Bounds the wrong way round: the loader names the line, the tuner (a study built in code)
  // the key, and both state the same expectation, from tune::check_free.
  try {
    (void)parse_study_file("[tune.free]\nk = [-0.1, -0.3]\n", "s.toml");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:2: tune.free.k: expected bounds [lo, hi] with lo < hi, each a finite number in (-0.5, 0], got [-0.1, -0.3]"),
              std::string::npos)
        << e.what();
  }
  sim::Study s;
  tune::Options o;
  o.free = {{"k", -0.1, -0.3, false}};
  try {
    tune::validate_problem(s, o);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tune.free.k: expected bounds [lo, hi] with lo < hi, each a finite number in (-0.5, 0], got [-0.1, -0.3]"),
              std::string::npos)
        << e.what();
  }
  // A positive gain's bounds are held to its key's domain (subsystem_fields(): > 0, finite).
  try {
    (void)parse_study_file("[tune.free]\nsub2.l1 = [0.0, 3.0]\n", "s.toml");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:2: tune.free.sub2.l1: expected bounds [lo, hi] with lo < hi, each a finite number > 0, got [0, 3]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace chaintune::io

namespace chaintune::io {
namespace {

TEST(StudyFile, TheLoaderAndTheSimulatorHoldTheSimulationToOneRule) {
  // A horizon that is no whole number of periods: the loader names the line, sim::validate (a
  // study built in code) the key, with the same words (sim::check_simulation).
  const std::string expected = "simulation.horizon: expected a whole number of control periods (0.003 s)";
  try {
    (void)parse_study_file("[simulation]\nhorizon = 1.0\ncontrol_period = 0.003\n", "s.toml");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:2: " + expected), std::string::npos) << e.what();
  }
  sim::Study s;
  s.simulation.horizon = 1.0;
  s.simulation.control_period = 0.003;
  try {
    sim::validate(s);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace chaintune::io
