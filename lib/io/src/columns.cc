#include "chaintune/io/columns.h"

#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "chaintune/io/montecarlo_report.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/tune_report.h"

namespace chaintune::io {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// Columns named by `header`, filled in row order by the adders.
class Builder {
 public:
  explicit Builder(std::string_view header) : names_(names_of(header)) {}
  void number(double x) { next<std::vector<double>>().push_back(x); }
  void number(const std::optional<double>& x) { number(x.value_or(kNaN)); }
  void integer(std::int64_t n) { next<std::vector<std::int64_t>>().push_back(n); }
  void text(std::string s) { next<std::vector<std::string>>().push_back(std::move(s)); }
  void end_row() { at_ = 0; }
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

}  // namespace

Columns trajectory_columns(const std::vector<sim::TrajectoryRow>& rows) {
  Builder b(trajectory_csv_header());
  for (const sim::TrajectoryRow& r : rows) {
    for (double v : trajectory_values(r)) b.number(v);
    b.end_row();
  }
  Columns out = b.take();
  if (rows.empty())
    for (Column& c : out) c.values = std::vector<double>{};
  return out;
}

Columns samples_columns(const montecarlo::Options& o, const std::vector<montecarlo::SampleRecord>& records) {
  Builder b(samples_header(o));
  for (const montecarlo::SampleRecord& r : records) {
    b.integer(r.index);
    for (double v : r.drawn) b.number(v);
    for (const auto& t : {r.settling1, r.settling2, r.settling}) b.number(t);
    for (double v : {r.peak[0], r.peak[1], r.variation[0], r.variation[1], r.residual_band}) b.number(v);
    for (const auto& pair : {r.a_b_ok, r.reaching_time_ok, r.reaching_rate_ok})
      for (bool ok : pair) b.integer(ok ? 1 : 0);
    for (const sim::NotSettled why : r.not_settled) b.text(not_settled_token(why));
    b.integer(r.outside_bounds ? 1 : 0);
    b.text(r.status());
    b.end_row();
  }
  return b.take();
}

Columns sweep_columns(const SweepFile& s, const std::vector<SweepRun>& runs, const std::vector<SweepResult>& results) {
  Builder b(sweep_csv_header(s));
  const bool numeric_axis = s.axis && !s.axis->numbers.empty();
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const SweepResult& r = results[j];
    b.integer(static_cast<std::int64_t>(j));
    b.text(s.variants[runs[j].variant].name);
    if (s.axis) {
      if (numeric_axis)
        b.number(s.axis->numbers[*runs[j].point]);
      else
        b.text(sweep_axis_value(s, runs[j]));
    }
    b.text(sim::status_name(r.status));
    b.number(r.tolerance);
    for (const auto& t : {r.settling[0], r.settling[1], r.overall, r.entered_too_late[0], r.entered_too_late[1]}) b.number(t);
    for (const auto* a : {&r.peak, &r.tv_rate, &r.residual, &r.energy, &r.itae})
      for (double x : *a) b.number(x);
    b.end_row();
  }
  return b.take();
}

Columns history_columns(const tune::TuneResult& r) {
  Builder b(history_csv_header(r));
  for (const tune::HistoryRow& h : r.history) {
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
    b.end_row();
  }
  Columns out = b.take();
  if (r.history.empty()) {  // each column's type, without a row to take it from
    for (std::size_t j = 0; j < out.size(); ++j) {
      if (j == 0 || j == 1 || j == 5 || j == 8) out[j].values = std::vector<std::int64_t>{};
      else if (j == 2) out[j].values = std::vector<std::string>{};
      else out[j].values = std::vector<double>{};
    }
  }
  return out;
}

}  // namespace chaintune::io
