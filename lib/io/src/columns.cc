#include "chaintune/io/columns.h"

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <variant>

#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/tune_report.h"

namespace chaintune::io {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::string_view kChecksHeader = "id,kind,status,subsystem,value,bound,relation,source,detail";

// The names of a CSV header line.
std::vector<std::string> names_of(std::string_view header) {
  std::vector<std::string> out;
  if (!header.empty() && header.back() == '\n') header.remove_suffix(1);
  std::size_t at = 0;
  while (true) {
    const std::size_t comma = header.find(',', at);
    out.emplace_back(header.substr(at, comma == std::string_view::npos ? std::string_view::npos : comma - at));
    if (comma == std::string_view::npos) break;
    at = comma + 1;
  }
  return out;
}

// Columns named by `header`, filled in row order by the adders. A column's type is the one its
// adder gives, so a table without rows takes its types from a prototype row, then drops it.
class Builder {
 public:
  explicit Builder(std::string_view header) : names_(names_of(header)) {}
  void number(double x) { next<std::vector<double>>().push_back(x); }
  void number(const std::optional<double>& x) { number(x.value_or(kNaN)); }
  void integer(std::int64_t n) { next<std::vector<std::int64_t>>().push_back(n); }
  void text(std::string s) { next<std::vector<std::string>>().push_back(std::move(s)); }
  void end_row() { at_ = 0; }
  // Drops the rows added so far (a prototype's), keeping each column's type.
  void drop_rows() {
    for (auto& c : columns_) std::visit([](auto& v) { v.clear(); }, c);
  }
  Columns take() {
    Columns out;
    for (std::size_t j = 0; j < names_.size(); ++j)
      out.push_back({names_[j], j < columns_.size() ? std::move(columns_[j]) : Column{}.values});
    return out;
  }

 private:
  template <class V>
  V& next() {
    if (columns_.size() <= at_) columns_.emplace_back(V{});
    return std::get<V>(columns_[at_++]);  // a column keeps its first row's type
  }
  std::vector<std::string> names_;
  std::vector<decltype(Column::values)> columns_;
  std::size_t at_ = 0;
};

// The table of `records`, each added by `row`; without records, typed by `prototype`'s row.
template <class R, class Row>
Columns table(std::string_view header, const std::vector<R>& records, const R& prototype, Row&& row) {
  Builder b(header);
  for (const R& r : records) {
    row(b, r);
    b.end_row();
  }
  if (records.empty()) {
    row(b, prototype);
    b.drop_rows();
  }
  return b.take();
}

}  // namespace

Columns trajectory_columns(const std::vector<sim::TrajectoryRow>& rows) {
  return table(trajectory_csv_header(), rows, sim::TrajectoryRow{}, [](Builder& b, const sim::TrajectoryRow& r) {
    for (double v : trajectory_values(r)) b.number(v);
  });
}

Columns samples_columns(const montecarlo::Options& o, const std::vector<montecarlo::SampleRecord>& records) {
  montecarlo::SampleRecord prototype;
  prototype.drawn.assign(o.vary.size(), kNaN);
  return table(samples_header(o), records, prototype, [](Builder& b, const montecarlo::SampleRecord& r) {
    b.integer(r.index);
    for (double v : r.drawn) b.number(v);
    for (const auto& t : {r.settling1, r.settling2, r.settling}) b.number(t);
    for (const auto* a : {&r.peak_torque, &r.torque_variation_rate})
      for (double x : *a) b.number(x);
    b.number(r.residual_band);
    for (const auto& pair : {r.a_b_aposteriori_holds, r.reaching_time_holds, r.reaching_rate_holds})
      for (bool ok : pair) b.integer(ok ? 1 : 0);
    for (const sim::NotSettled why : r.not_settled) b.text(not_settled_token(why));
    b.integer(r.outside_bounds ? 1 : 0);
    b.text(r.status());
  });
}

Columns sweep_columns(const SweepFile& s, const std::vector<SweepRun>& runs, const std::vector<SweepResult>& results) {
  const bool numeric_axis = s.axis && !s.axis->numbers.empty();
  std::vector<std::size_t> rows(runs.size());
  for (std::size_t j = 0; j < rows.size(); ++j) rows[j] = j;
  const SweepResult blank{};
  return table(sweep_csv_header(s), rows, std::size_t{0}, [&](Builder& b, std::size_t j) {
    const bool prototype = runs.empty();
    const SweepResult& r = prototype ? blank : results[j];
    b.integer(static_cast<std::int64_t>(j));
    b.text(prototype ? std::string() : s.variants[runs[j].variant].name);
    if (s.axis) {
      if (numeric_axis)
        b.number(prototype ? kNaN : s.axis->numbers[*runs[j].point]);
      else
        b.text(prototype ? std::string() : sweep_axis_value(s, runs[j]));
    }
    b.text(sim::status_name(r.status));
    b.number(r.tolerance);
    for (const auto& t : {r.settling[0], r.settling[1], r.overall, r.entered_too_late[0], r.entered_too_late[1]}) b.number(t);
    for (const auto* a : {&r.peak_torque, &r.torque_variation_rate, &r.residual_band, &r.energy, &r.itae})
      for (double x : *a) b.number(x);
  });
}

Columns history_columns(const tune::TuneResult& r) {
  return table(history_csv_header(r), r.history, tune::HistoryRow{}, [&](Builder& b, const tune::HistoryRow& h) {
    b.integer(h.evaluation);
    b.integer(h.round);
    b.text(h.phase);
    b.number(h.objective);
    b.number(h.worst_cost);
    b.integer(h.feasible ? 1 : 0);
    b.number(h.violation);
    b.number(h.best_worst_cost);
    b.integer(static_cast<std::int64_t>(h.w_size));
    b.number(h.elapsed);
    b.number(std::isfinite(h.sampled_value) ? h.sampled_value : kNaN);  // NaN without sampled scenarios
    for (std::size_t i = 0; i < r.names.size(); ++i) b.number(i < h.parameters.size() ? h.parameters[i] : kNaN);
  });
}

Columns checks_columns(const verify::Report& report) {
  return table(kChecksHeader, report.checks, verify::Check{}, [](Builder& b, const verify::Check& c) {
    b.text(c.id);
    b.text(std::string(verify::to_string(c.kind)));
    b.text(std::string(verify::to_string(c.status)));
    b.integer(c.subsystem.value_or(0));
    b.number(c.value);
    b.number(c.bound);
    b.text(c.relation);
    b.text(c.source);
    b.text(c.detail);
  });
}

}  // namespace chaintune::io
