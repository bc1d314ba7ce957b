// Every options field is defined once (chaintune/core/fields.h): the loader, the resolved-study
// writer, the options' validate() and docs/study-file.md must all agree with its list. Each
// section is checked key by key: another value of the key's domain loads into the field and
// survives the resolved study; a value just outside it is refused by the loader and by
// validate() with the same key; the docs' tables are the generated ones.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/study_file.h"
#include "chaintune/model/fields.h"
#include "chaintune/sim/study_fields.h"

namespace chaintune::io {
namespace {

using Kind = FieldSpec::Kind;

// Keys whose other value, or whose companions, the domain alone does not give.
const std::map<std::string, std::string> kOtherText = {
    {"simulation.engine", "\"scalar\""},
    {"tune.censored_value", "100"},
    {"target.amplitude", "[0.5, 0.5]"},  // with c = [1, 0], an amplitude of 1 takes f1 to zero
};
const std::map<std::string, std::string> kCompanions = {
    {"simulation.horizon", "control_period = 0.001\n"},
    {"simulation.mode", "sign_estimate = \"oracle\"\n"},
};

std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = format_number(x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";  // a float, not an integer
  return s;
}

// Another value of the field's domain than `x` (finite, where the domain allows).
double other_number(const FieldSpec& f, double x) {
  const double finite = std::isfinite(x) ? x : 1.0;
  for (double y : {2 * finite, finite + 1, (finite + f.hi) / 2, (f.lo + finite) / 2, 1.0, 0.5, -1.0})
    if (std::isfinite(y) && y != x && f.contains(y)) return y;
  ADD_FAILURE() << f.key << ": no other value found";
  return x;
}

FieldValue other_value(const FieldSpec& f, const FieldValue& v, std::size_t entries) {
  switch (f.kind) {
    case Kind::kInteger: return {{}, f.contains(static_cast<double>(v.n + 1)) ? v.n + 1 : static_cast<long>(f.lo)};
    case Kind::kBoolean: return {{v.x.at(0) != 0.0 ? 0.0 : 1.0}};
    case Kind::kChoice: {
      const double last = static_cast<double>(f.choices.size() - 1);
      return {{v.x.at(0) == last ? 0.0 : last}};
    }
    case Kind::kNumber: return {{other_number(f, v.x.empty() ? 0.0 : v.x[0])}};
    case Kind::kNumbers: {
      FieldValue out;
      if (v.x.empty()) out.x.assign(std::max<std::size_t>(entries, 1), 0.5);
      for (double x : v.x) out.x.push_back(other_number(f, x));
      return out;
    }
    case Kind::kText:
    case Kind::kTexts: {
      FieldValue out;
      out.s = {v.s.empty() || v.s[0] != "other" ? "other" : "another"};
      return out;
    }
    case Kind::kChoices: {  // the last name, then the first
      FieldValue out;
      out.x = {static_cast<double>(f.choices.size() - 1), 0.0};
      if (v.x == out.x) out.x = {0.0, 1.0};
      return out;
    }
    case Kind::kLiterals: {  // a sweep axis' values
      FieldValue out;
      out.s = {v.s.empty() || v.s[0] != "1.0" ? "1.0" : "2.0"};
      out.x = {v.s.empty() || v.s[0] != "1.0" ? 1.0 : 2.0};
      return out;
    }
    case Kind::kNumberOrText: {  // metrics.dwell: seconds, or a percentage
      FieldValue out;
      if (v.x.empty()) out.x = {3.0};
      else out.s = {"25%"};
      return out;
    }
  }
  return v;
}

std::string toml_text(const FieldSpec& f, const FieldValue& v) {
  switch (f.kind) {
    case Kind::kInteger: return std::to_string(v.n);
    case Kind::kBoolean: return v.x.at(0) != 0.0 ? "true" : "false";
    case Kind::kChoice: return "\"" + std::string(f.choices[static_cast<std::size_t>(v.x.at(0))]) + "\"";
    case Kind::kNumber: return number_text(v.x.at(0));
    case Kind::kNumbers: {
      std::string s = "[";
      for (std::size_t i = 0; i < v.x.size(); ++i) s += (i ? ", " : "") + number_text(v.x[i]);
      return s + "]";
    }
    case Kind::kText:
    case Kind::kTexts: return f.text(v);
    case Kind::kNumberOrText: return v.x.empty() ? f.text(v) : number_text(v.x[0]);
    case Kind::kChoices:
    case Kind::kLiterals: return f.text(v);
  }
  return "";
}

bool same(const FieldValue& a, const FieldValue& b) { return a.x == b.x && a.n == b.n && a.s == b.s; }

// One section: its TOML path, the lines it needs besides the key, the study around it, the
// object its keys fill, and the validate() that checks it in code (none for a section only the
// loader reads).
template <typename O>
struct Section {
  std::string path;
  std::span<const Field<O>> list;
  std::function<O&(StudyFile&)> object;
  std::string inside;   // lines inside the section ("type = \"sine\"")
  std::string outside;  // other sections the study needs
  std::function<void(const StudyFile&)> validate;

  [[nodiscard]] std::string text(const std::string& lines) const {
    return outside + "\n[" + path + "]\n" + inside + lines;
  }
  // How many numbers `f` holds in `file`: its own, or those of the key it is sized like.
  [[nodiscard]] std::size_t entries(const Field<O>& f, StudyFile& file) const {
    const Field<O>& like = f.size_like.empty() ? f : *find_field(list, f.size_like);
    return like.get(object(file)).x.size();
  }
};

template <typename O>
void check_round_trips(const Section<O>& s) {
  for (const Field<O>& f : s.list) {
    const std::string key = s.path + "." + std::string(f.key);
    SCOPED_TRACE(key);
    StudyFile base = parse_study_file(s.text(""), "s.toml");
    const FieldValue before = f.get(s.object(base));
    const FieldValue x = other_value(f, before, s.entries(f, base));
    const auto other = kOtherText.find(key);
    std::string line = std::string(f.key) + " = " + (other != kOtherText.end() ? other->second : toml_text(f, x)) + "\n";
    if (const auto c = kCompanions.find(key); c != kCompanions.end()) line += c->second;
    StudyFile a = parse_study_file(s.text(line), "s.toml");
    const FieldValue loaded = f.get(s.object(a));
    if (other == kOtherText.end()) {
      EXPECT_TRUE(same(loaded, x)) << "loaded " << f.text(loaded) << ", wrote " << f.text(x);
    }
    EXPECT_FALSE(same(loaded, before)) << "the key did not reach its field";
    StudyFile b = parse_study_file(resolved_study_toml(a), "resolved.toml");
    EXPECT_TRUE(same(f.get(s.object(b)), loaded)) << "the resolved study wrote " << f.text(f.get(s.object(b)));
  }
}

// A value just outside the domain, or none if the domain has no end to step over.
std::optional<FieldValue> outside_value(const FieldSpec& f, std::size_t entries) {
  if (f.kind == Kind::kChoice || f.kind == Kind::kBoolean) return std::nullopt;
  if (f.kind == Kind::kNumberOrText) {
    FieldValue out;
    out.s = {"0%"};
    return out;
  }
  if (f.kind == Kind::kChoices) return FieldValue{{static_cast<double>(f.choices.size())}};  // no name
  const double bad = std::isfinite(f.lo) ? f.lo - 1 : (std::isfinite(f.hi) ? f.hi + 1 : NAN);
  if (std::isnan(bad)) return std::nullopt;
  if (f.kind == Kind::kInteger) return FieldValue{{}, static_cast<long>(bad)};
  if (f.kind == Kind::kNumber) return FieldValue{{bad}};
  FieldValue out;
  out.x.assign(std::max<std::size_t>(entries, 1), bad);
  return out;
}

template <typename O>
void check_refusals(const Section<O>& s) {
  for (const Field<O>& f : s.list) {
    const std::string key = s.path + "." + std::string(f.key);
    SCOPED_TRACE(key);
    StudyFile base = parse_study_file(s.text(""), "s.toml");
    const std::optional<FieldValue> bad = outside_value(f, s.entries(f, base));
    if (!bad) continue;
    ASSERT_FALSE(f.contains(*bad));
    // A number's domain in the words of an error, the same from the loader and from validate().
    const bool number = f.kind == FieldSpec::Kind::kNumber || f.kind == FieldSpec::Kind::kNumbers ||
                        f.kind == FieldSpec::Kind::kInteger;
    const std::string words = f.kind == FieldSpec::Kind::kNumber    ? f.expected_number()
                              : f.kind == FieldSpec::Kind::kNumbers ? f.expected_numbers(f.size)
                              : f.kind == FieldSpec::Kind::kInteger ? f.expected_integer()
                                                                    : f.domain();
    try {
      (void)parse_study_file(s.text(std::string(f.key) + " = " + toml_text(f, *bad) + "\n"), "s.toml");
      ADD_FAILURE() << "the loader accepted " << f.text(*bad);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      if (number && f.size_like.empty() && !f.scalar_fills) {
        EXPECT_NE(std::string(e.what()).find("expected " + words + ", got"), std::string::npos) << e.what();
      }
    }
    if (!s.validate) continue;
    f.set(s.object(base), *bad);
    if (f.get(s.object(base)).is_unsigned) continue;  // -1 is no value of an unsigned seed in code
    try {
      s.validate(base);
      ADD_FAILURE() << "validate accepted " << f.text(*bad);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("expected " + words), std::string::npos) << e.what();
    }
  }
}

template <typename O>
void check(const Section<O>& s) {
  check_round_trips(s);
  check_refusals(s);
}

void validate_study(const StudyFile& f) { sim::validate(f.study); }

const char* kTune = "[actuator]\ntau_max = 50.0\n[tune.free]\nsub2.l1 = [0.5, 2.0]\n";

TEST(Fields, EverySectionOfTheStudyFileFollowsItsList) {
  check(Section<sim::SimulationOptions>{"simulation", sim::simulation_fields(),
                                        [](StudyFile& f) -> auto& { return f.study.simulation; }, "", "",
                                        validate_study});
  check(Section<model::ErrorState>{"initial", sim::initial_fields(),
                                   [](StudyFile& f) -> auto& { return f.study.initial; }, "", "", validate_study});
  check(Section<sim::Study>{"target", sim::target_margin_fields(), [](StudyFile& f) -> auto& { return f.study; },
                            "", "", validate_study});
  check(Section<sim::Study>{"actuator", sim::actuator_fields(), [](StudyFile& f) -> auto& { return f.study; }, "",
                            "", validate_study});
  check(Section<sim::MetricsOptions>{"metrics", sim::metrics_fields(),
                                     [](StudyFile& f) -> auto& { return f.study.metrics; }, "", "", validate_study});
  check(Section<sim::Imperfections>{"imperfections", sim::imperfections_fields(),
                                    [](StudyFile& f) -> auto& { return f.study.imperfections; }, "", "",
                                    validate_study});
  check(Section<sim::Study>{"controller", sim::controller_fields(), [](StudyFile& f) -> auto& { return f.study; },
                            "", "", validate_study});
  // Gains built in code may leave the file's domains (any finite gains run; a diverged run is
  // reported), so only the loader refuses them.
  for (int i = 1; i <= 2; ++i)
    check(Section<control::SubsystemGains>{"controller.sub" + std::to_string(i), control::subsystem_fields(),
                                           [i](StudyFile& f) -> auto& { return i == 1 ? f.study.gains.sub1 : f.study.gains.sub2; },
                                           "", "", {}});
  check(Section<verify::Options>{"verify", verify::verify_fields(), [](StudyFile& f) -> auto& { return f.verify; },
                                 "", "", [](const StudyFile& f) { verify::validate(f.verify); }});
  check(Section<verify::PrintedParameters>{"verify.printed", verify::printed_fields(),
                                           [](StudyFile& f) -> auto& { return f.verify.printed; }, "", "", {}});
  check(Section<verify::PrintedSubsystem>{"verify.printed.sub2", verify::printed_subsystem_fields(),
                                          [](StudyFile& f) -> auto& { return f.verify.printed.sub2; }, "", "", {}});
  const auto validate_tune = [](const StudyFile& f) { f.tune->validate(); };
  check(Section<tune::Options>{"tune", tune::tune_fields(), [](StudyFile& f) -> auto& { return *f.tune; }, "",
                               kTune, validate_tune});
  check(Section<tune::DisturbanceClass>{"tune.adversary", tune::adversary_fields(),
                                        [](StudyFile& f) -> auto& { return f.tune->adversary; }, "", kTune,
                                        validate_tune});
  check(Section<tune::Options>{"tune.sampled", tune::sampled_fields(), [](StudyFile& f) -> auto& { return *f.tune; },
                               "", std::string(kTune) + "[montecarlo]\n", validate_tune});
  // [tune.front]'s axes (its include names files, which the loader loads: tested in the CLI's).
  check(Section<tune::Options>{"tune.front", tune::front_fields().first(1), [](StudyFile& f) -> auto& { return *f.tune; },
                               "", kTune, validate_tune});
  check(Section<montecarlo::Options>{"montecarlo", montecarlo::montecarlo_fields(),
                                     [](StudyFile& f) -> auto& { return *f.montecarlo; }, "", "",
                                     [](const StudyFile& f) { f.montecarlo->validate(); }});
}

// The alternative of a target or disturbance variant that a loaded study holds.
template <typename T>
T& target_of(StudyFile& f) {
  return const_cast<T&>(std::get<T>(f.study.target.variant()));
}
template <typename T>
T& d1_of(StudyFile& f) {
  return const_cast<T&>(std::get<T>(f.study.d1.spec()));
}

template <typename T>
void check_target(const std::string& type) {
  SCOPED_TRACE(type);
  check(Section<T>{"target", model::fields(T{}), target_of<T>, "type = \"" + type + "\"\n", "", {}});
}
template <typename T>
void check_disturbance(const std::string& type, const std::string& lines = "") {
  SCOPED_TRACE(type);
  check(Section<T>{"disturbance.d1", model::fields(T{}), d1_of<T>, "type = \"" + type + "\"\n" + lines, "", {}});
}

TEST(Fields, EveryTargetAndDisturbanceTypeFollowsItsList) {
  check_target<model::ConstantVelocityTarget>("constant_velocity");
  check_target<model::SinusoidTarget>("sinusoid");
  check_target<model::LaneChangeTarget>("lane_change");
  check_disturbance<model::ConstantDisturbance>("constant");
  check_disturbance<model::SineDisturbance>("sine");
  check_disturbance<model::SlopeLimitedDisturbance>("slope_limited");
  check_disturbance<model::NoiseDisturbance>("noise");
}

TEST(Fields, AMultisineSizesItsArraysLikeItsAmplitudes) {
  // amplitude is required; omega and phase default to as many entries as it has.
  const sim::Study s = parse_study("[disturbance.d1]\ntype = \"multisine\"\namplitude = [0.1, 0.2, 0.3]\n", "s.toml");
  const auto& m = std::get<model::MultisineDisturbance>(s.d1.spec());
  EXPECT_EQ(m.omega, std::vector<double>(3, 1.0));
  EXPECT_EQ(m.phase, std::vector<double>(3, 0.0));
  EXPECT_THROW((void)parse_study("[disturbance.d1]\ntype = \"multisine\"\n", "s.toml"), InputError);
  EXPECT_THROW((void)parse_study("[disturbance.d1]\ntype = \"multisine\"\namplitude = [0.1, 0.2]\nomega = [1.0]\n",
                                 "s.toml"),
               InputError);
}

TEST(Fields, SeedsBuiltInCodeMayExceedWhatAFileHolds) {
  // A file's seed is at most 2^63 - 1 (a TOML integer); the certificate's stream mixes the tune
  // seed into a 64-bit one, so validate() takes every unsigned seed.
  montecarlo::Options o;
  o.seed = (std::uint64_t{1} << 63) + 5;
  EXPECT_NO_THROW(o.validate());
  sim::Imperfections m;
  m.seed = ~std::uint64_t{0};
  EXPECT_NO_THROW(m.validate());
  EXPECT_EQ(find_field(montecarlo::montecarlo_fields(), "seed")->text(find_field(montecarlo::montecarlo_fields(), "seed")->get(o)),
            "9223372036854775813");
}

TEST(Fields, TheDocsTablesAreTheGeneratedOnes) {
  std::ifstream in(std::string(CHAINTUNE_SOURCE_DIR) + "/docs/study-file.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string docs = ss.str();
  std::set<std::string> names;
  for (const FieldTable& t : field_tables()) {
    names.insert(t.name);
    const std::string marker = "<!-- fields " + t.name + " -->\n";
    const auto at = docs.find(marker);
    ASSERT_NE(at, std::string::npos) << "docs/study-file.md has no table " << t.name
                                     << " (build and run tests/io/field_tables to write them)";
    const std::size_t end = at + marker.size() + t.markdown.size();
    EXPECT_EQ(docs.substr(at + marker.size(), t.markdown.size()), t.markdown)
        << "docs/study-file.md's table " << t.name << " is not the generated one (run field_tables):\n"
        << t.markdown;
    EXPECT_TRUE(end >= docs.size() || docs[end] != '|') << t.name << ": rows after the generated table";
  }
  const std::regex marker("<!-- fields ([a-z_.]+) -->");
  for (auto it = std::sregex_iterator(docs.begin(), docs.end(), marker); it != std::sregex_iterator(); ++it)
    EXPECT_TRUE(names.count((*it)[1].str())) << "docs/study-file.md names an unknown table " << (*it)[1].str();
}

}  // namespace
}  // namespace chaintune::io

namespace chaintune {
namespace {

enum class Colour { kRed, kBlue };
constexpr std::string_view kColours[] = {"red", "blue"};
struct Derived {
  double x = 0.0;
  long n = 1;
  bool on = false;
  Colour colour = Colour::kRed;
  std::array<double, 3> xyz{};
  std::vector<double> many;
  std::optional<double> maybe;
  std::vector<Colour> colours;
  std::optional<long> odd;
  std::vector<Literal> values;
};

TEST(FieldList, ANumbersDomainIsStatedInOneWording) {
  // What the loader and validate() both say (the loader's wording, kept from before the lists).
  EXPECT_EQ((FieldSpec{.key = "x", .lo = 0.0, .lo_open = true}.expected_number()), "a finite number > 0");
  EXPECT_EQ((FieldSpec{.key = "x", .lo = 0.0, .allow_infinite = true}.expected_number()), "a number >= 0");
  EXPECT_EQ((FieldSpec{.key = "x", .lo = -1.0, .hi = 0.0, .lo_open = true}.expected_number()),
            "a finite number in (-1, 0]");
  EXPECT_EQ((FieldSpec{.key = "x", .hi = 0.5, .hi_open = true}.expected_number()), "a finite number < 0.5");
  EXPECT_EQ(FieldSpec{}.expected_number(), "a finite number");
  EXPECT_EQ((FieldSpec{.key = "x", .lo = 0.0}.expected_numbers(2)), "an array of 2 of finite numbers >= 0");
  EXPECT_EQ((FieldSpec{.key = "x", .lo = 0.0, .lo_open = true}.expected_numbers(-1)), "an array of finite numbers > 0");
  EXPECT_EQ((FieldSpec{.key = "n", .kind = FieldSpec::Kind::kInteger, .lo = 1, .hi = 10000}.expected_integer()),
            "an integer in [1, 10000]");
  EXPECT_EQ((FieldSpec{.key = "n", .kind = FieldSpec::Kind::kInteger, .lo = 0}.expected_integer()), "an integer >= 0");
}

TEST(FieldList, KindEntriesAndAbsenceComeFromTheMembersType) {
  using O = Derived;
  EXPECT_EQ(field<&O::x>({.key = "x"}).kind, FieldSpec::Kind::kNumber);
  EXPECT_EQ(field<&O::n>({.key = "n"}).kind, FieldSpec::Kind::kInteger);
  EXPECT_EQ(field<&O::on>({.key = "on"}).kind, FieldSpec::Kind::kBoolean);
  EXPECT_EQ(field<&O::colour>({.key = "colour", .choices = kColours}).kind, FieldSpec::Kind::kChoice);
  const auto colours = field<&O::colours>({.key = "colours", .choices = kColours});
  EXPECT_EQ(colours.kind, FieldSpec::Kind::kChoices);
  O o;
  o.colours = {Colour::kBlue, Colour::kRed};
  EXPECT_EQ(colours.text(colours.get(o)), "[\"blue\", \"red\"]");
  EXPECT_THROW((void)field<&O::colours>({.key = "colours"}), std::logic_error);
  const auto xyz = field<&O::xyz>({.key = "xyz"});
  EXPECT_EQ(xyz.kind, FieldSpec::Kind::kNumbers);
  EXPECT_EQ(xyz.size, 3);
  EXPECT_EQ(field<&O::many>({.key = "many"}).size, -1);
  EXPECT_TRUE(field<&O::maybe>({.key = "maybe"}).optional);
  // What contradicts the type is refused where the list is built.
  EXPECT_THROW((void)field<&O::xyz>({.key = "xyz", .size = 2}), std::logic_error);
  EXPECT_THROW((void)field<&O::colour>({.key = "colour"}), std::logic_error);
  EXPECT_THROW((void)field<&O::x>({.key = "x", .choices = kColours}), std::logic_error);
  EXPECT_THROW((void)field<&O::x>({.key = "x", .optional = true}), std::logic_error);
}

// A sweep axis' values: TOML texts, all numbers or none, and back.
TEST(FieldList, LiteralsAreAllNumbersOrNone) {
  using O = Derived;
  const auto f = field<&O::values>({.key = "values", .required = true});
  EXPECT_EQ(f.kind, FieldSpec::Kind::kLiterals);
  O o;
  EXPECT_FALSE(f.contains(f.get(o)));  // required: none is not a value
  o.values = {{"0.001", 0.001}, {"2", 2.0}};
  EXPECT_TRUE(f.contains(f.get(o)));
  EXPECT_EQ(f.text(f.get(o)), "[0.001, 2]");
  O back;
  f.set(back, f.get(o));
  EXPECT_EQ(back.values, o.values);
  o.values = {{"\"continuous\"", std::nullopt}, {"true", std::nullopt}};
  EXPECT_TRUE(f.contains(f.get(o)));
  f.set(back, f.get(o));
  EXPECT_EQ(back.values, o.values);
  o.values = {{"1", 1.0}, {"\"x\"", std::nullopt}};
  EXPECT_FALSE(f.contains(f.get(o)));
}

// An optional integer (controller.p, .q): absent is a value, present is held to [lo, hi] and to
// its `accepts`, in its `expected` words.
TEST(FieldList, AnOptionalIntegerIsAbsentOrInItsDomain) {
  using O = Derived;
  const auto f = field<&O::odd>({.key = "odd", .lo = 1, .hi = 9, .accepts = [](const FieldValue& v) { return v.n % 2 != 0; },
                                 .expected = "an odd integer in [1, 9]"});
  EXPECT_EQ(f.kind, FieldSpec::Kind::kInteger);
  EXPECT_TRUE(f.optional);
  O o;
  EXPECT_TRUE(f.contains(f.get(o)));
  EXPECT_EQ(f.text(f.get(o)), "none");
  EXPECT_EQ(f.domain(), "an odd integer in [1, 9]");
  for (long n : {1L, 3L, 9L}) {
    o.odd = n;
    EXPECT_TRUE(f.contains(f.get(o))) << n;
    O back;
    f.set(back, f.get(o));
    EXPECT_EQ(back.odd, n);
  }
  o.odd = 7;
  EXPECT_EQ(f.text(f.get(o)), "7");
  for (long n : {-1L, 0L, 4L, 11L}) {
    o.odd = n;
    EXPECT_FALSE(f.contains(f.get(o))) << n;
    try {
      check_field(f, f.get(o), "s");
      FAIL() << n;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("s.odd: expected an odd integer in [1, 9], got " + std::to_string(n)),
                std::string::npos)
          << e.what();
    }
  }
  O absent;
  absent.odd = 5;
  f.set(absent, FieldValue{});
  EXPECT_FALSE(absent.odd);
}

}  // namespace
}  // namespace chaintune

namespace chaintune::io {
namespace {

TEST(FieldList, ASeedAboveWhatAFileHoldsIsRefusedNotWrittenNegative) {
  StudyFile f;
  f.montecarlo = montecarlo::Options{};
  f.montecarlo->seed = (std::uint64_t{1} << 63) + 5;  // built in code: a TOML integer holds no more
  try {
    (void)resolved_study_toml(f);
    FAIL() << "written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed: expected an integer below 2^63"), std::string::npos) << e.what();
  }
  f.montecarlo->seed = (std::uint64_t{1} << 63) - 1;  // the largest that is: written and read back
  EXPECT_EQ(parse_study_file(resolved_study_toml(f), "s.toml").montecarlo->seed, f.montecarlo->seed);
}

}  // namespace
}  // namespace chaintune::io
