// The [simulation] keys are defined once (chaintune/sim/simulation_fields.h): the loader, the
// resolved-study writer, validate() and docs/study-file.md must all agree with that list.

#include "chaintune/sim/simulation_fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/io/study_file.h"

namespace chaintune::io {
namespace {

// A value inside the field's domain other than the default (a choice: the last one).
double other_value(const sim::SimulationField& f, const sim::SimulationOptions& base) {
  using Kind = sim::SimulationField::Kind;
  if (f.kind == Kind::kChoice) return static_cast<double>(f.choices.size() - 1);
  const double x = f.get(base);
  return f.kind == Kind::kInteger ? x + 1 : (x > 0 ? x * 2 : 0.5);
}
std::string toml_value(const sim::SimulationField& f, double x) {
  if (f.kind == sim::SimulationField::Kind::kChoice) return "\"" + std::string(f.choices[static_cast<std::size_t>(x)]) + "\"";
  return format_number(x);
}

TEST(SimulationFields, TheDocsTableIsTheGeneratedOne) {
  std::ifstream in(std::string(CHAINTUNE_SOURCE_DIR) + "/docs/study-file.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string docs = ss.str();
  const auto start = docs.find("## `[simulation]`\n\n");
  ASSERT_NE(start, std::string::npos);
  const std::string table = sim::simulation_fields_markdown();
  EXPECT_EQ(docs.substr(start + 19, table.size()), table) << "docs/study-file.md's [simulation] table should read:\n"
                                                          << table;
}

TEST(SimulationFields, EveryKeyReadsWritesAndRoundTripsThroughItsDefinition) {
  // A study that sets each key in turn to another value of its domain: the loader reads it into
  // the field, and the resolved study writes it back so that it loads to the same value.
  for (const sim::SimulationField& f : sim::simulation_fields()) {
    SCOPED_TRACE(std::string(f.key));
    const double x = other_value(f, sim::SimulationOptions{});
    std::string text = "[simulation]\n" + std::string(f.key) + " = " + toml_value(f, x) + "\n";
    if (f.key == "horizon") text += "control_period = 0.001\n";
    if (f.key == "mode") text += "sign_estimate = \"oracle\"\n";
    if (f.key == "engine") text = "[simulation]\nengine = \"scalar\"\n";
    const double want = f.key == "engine" ? 1.0 : x;
    const sim::Study a = parse_study(text, "s.toml");
    EXPECT_EQ(f.get(a.simulation), want);
    const sim::Study b = parse_study(resolved_study_toml(a), "resolved.toml");
    EXPECT_EQ(f.get(b.simulation), want);
  }
}

TEST(SimulationFields, TheLoaderAndValidateRefuseTheSameValuesWithTheSameKey) {
  // Just outside each numeric domain: the file is refused naming the key, and a study built in
  // code with that value is refused by validate() naming the same key.
  using Kind = sim::SimulationField::Kind;
  for (const sim::SimulationField& f : sim::simulation_fields()) {
    if (f.kind == Kind::kChoice) continue;
    SCOPED_TRACE(std::string(f.key));
    const double bad = f.kind == Kind::kInteger ? (std::isfinite(f.hi) ? f.hi + 1 : f.lo - 1) : f.lo - 1;
    const std::string key = "simulation." + std::string(f.key);
    try {
      (void)parse_study("[simulation]\n" + std::string(f.key) + " = " + format_number(bad) + "\n", "s.toml");
      ADD_FAILURE() << "loader accepted " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
    sim::Study s = parse_study("", "s.toml");
    f.set(s.simulation, bad);
    try {
      sim::validate(s);
      ADD_FAILURE() << "validate accepted " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(f.domain()), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace chaintune::io
