// The typed columns the binding hands to NumPy against the CSV text written from the same
// records: the same names, the same number of rows, and every cell the same value (an empty
// cell is NaN in a number column, "" in a text column), each column of one type.

#include "chaintune/io/columns.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/sim/simulator.h"

namespace chaintune::io {
namespace {

std::vector<std::vector<std::string>> cells_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::string cell;
    for (char c : line) {
      if (c == ',') {
        row.push_back(cell);
        cell.clear();
      } else if (c != '"') {
        cell += c;
      }
    }
    row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

void expect_same(const Columns& table, const std::string& csv) {
  const auto rows = cells_of(csv);
  ASSERT_FALSE(rows.empty());
  ASSERT_EQ(table.size(), rows[0].size());
  for (std::size_t j = 0; j < table.size(); ++j) {
    EXPECT_EQ(table[j].name, rows[0][j]);
    std::visit(
        [&](const auto& values) {
          ASSERT_EQ(values.size(), rows.size() - 1) << table[j].name;
          for (std::size_t i = 0; i < values.size(); ++i) {
            const std::string& cell = rows[i + 1][j];
            using V = std::decay_t<decltype(values[i])>;
            if constexpr (std::is_same_v<V, std::string>) {
              EXPECT_EQ(values[i], cell) << table[j].name << " row " << i;
            } else if constexpr (std::is_same_v<V, double>) {
              if (cell.empty()) {
                EXPECT_TRUE(std::isnan(values[i])) << table[j].name << " row " << i;
              } else {
                EXPECT_EQ(values[i], std::stod(cell)) << table[j].name << " row " << i;
              }
            } else {
              EXPECT_EQ(values[i], std::stoll(cell)) << table[j].name << " row " << i;
            }
          }
        },
        table[j].values);
  }
}

TEST(Columns, TrajectoryAgreesWithTrajectoryCsv) {
  sim::Study s;
  s.simulation.horizon = 2.0;
  s.simulation.log_decimation = 50;
  sim::TrajectoryLog log;
  (void)sim::simulate(s, &log);
  ASSERT_GT(log.rows.size(), 10u);
  const Columns table = trajectory_columns(log.rows);
  expect_same(table, trajectory_csv(log));
  for (const Column& c : table) EXPECT_TRUE(std::holds_alternative<std::vector<double>>(c.values)) << c.name;
}

TEST(Columns, SamplesAgreeWithSamplesCsvWhateverTheirValues) {
  montecarlo::Options o;
  o.vary = {{"initial.e1", montecarlo::Distribution::uniform(0.0, 1.0)}};
  std::vector<montecarlo::SampleRecord> records(3);
  for (std::size_t i = 0; i < records.size(); ++i) {
    montecarlo::SampleRecord& r = records[i];
    r.index = static_cast<long>(i);
    r.drawn = {0.25 * static_cast<double>(i)};
    r.settling1 = 1.5;
    r.peak_torque = {1.0, 2.0};
    r.a_b_aposteriori_holds = {true, i != 1};
  }
  records[0].settling2 = 2.5;
  records[0].settling = 2.5;
  records[1].not_settled[1] = sim::NotSettled::kEnteredTooLate;  // the others settled: "" cells
  records[2].diverged = true;
  std::string csv = samples_header(o);
  for (const auto& r : records) append_sample_row(csv, r);
  const Columns table = samples_columns(o, records);
  expect_same(table, csv);
  // Fixed types: the index and flags integers, not_settled text even where every cell is "".
  EXPECT_TRUE(std::holds_alternative<std::vector<std::int64_t>>(table.front().values));
  for (const Column& c : table) {
    if (c.name == "not_settled_1" || c.name == "not_settled_2" || c.name == "status") {
      EXPECT_TRUE(std::holds_alternative<std::vector<std::string>>(c.values)) << c.name;
    }
  }
}

// Each column's type (its variant's index), in order.
std::vector<std::size_t> types_of(const Columns& table) {
  std::vector<std::size_t> out;
  for (const Column& c : table) out.push_back(c.values.index());
  return out;
}

// A table without rows has the columns and the types of one with rows: a dtype never depends on
// the data, not even on there being none.
TEST(Columns, ATableWithoutRowsHasTheTypesOfOneWithRows) {
  constexpr std::size_t kNumber = 0, kInteger = 1, kText = 2;
  montecarlo::Options o;
  o.vary = {{"initial.e1", montecarlo::Distribution::uniform(0.0, 1.0)}};
  montecarlo::SampleRecord sample;
  sample.drawn = {0.5};
  const auto samples = types_of(samples_columns(o, {sample}));
  EXPECT_EQ(types_of(samples_columns(o, {})), samples);
  EXPECT_EQ(samples.front(), kInteger);
  EXPECT_EQ(samples.back(), kText);  // status
  EXPECT_EQ(samples[1], kNumber);    // the drawn initial.e1

  tune::TuneResult r;
  r.names = {"k", "sub2.l1"};
  r.history.push_back({});
  r.history.back().phase = "global";
  r.history.back().parameters = {-0.25, 1.0};
  const auto history = types_of(history_columns(r));
  r.history.clear();
  EXPECT_EQ(types_of(history_columns(r)), history);
  EXPECT_EQ(history.size(), 13u);
  EXPECT_EQ(history[2], kText);  // phase

  SweepFile s;
  s.variants.push_back({.name = "paper"});
  SweepAxis axis;
  axis.key = "simulation.control_period";
  axis.numbers = {0.01};
  s.axis = axis;
  SweepRun run;
  run.point = 0;
  const auto sweep = types_of(sweep_columns(s, {run}, {SweepResult{}}));
  EXPECT_EQ(types_of(sweep_columns(s, {}, {})), sweep);
  EXPECT_EQ(sweep[1], kText);    // variant
  EXPECT_EQ(sweep[2], kNumber);  // a numeric axis

  verify::Report report;
  report.checks.push_back(verify::Check("lemma4.k_range", verify::Kind::kAPriori, std::nullopt, "(7)"));
  const auto checks = types_of(checks_columns(report));
  EXPECT_EQ(types_of(checks_columns(verify::Report{})), checks);
  EXPECT_EQ(checks, (std::vector<std::size_t>{kText, kText, kText, kInteger, kNumber, kNumber, kText, kText, kText}));

  const auto trajectory = types_of(trajectory_columns({}));
  EXPECT_EQ(trajectory.size(), types_of(trajectory_columns({sim::TrajectoryRow{}})).size());
  for (std::size_t t : trajectory) EXPECT_EQ(t, kNumber);
}

}  // namespace
}  // namespace chaintune::io
