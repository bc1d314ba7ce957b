#include "chaintune/sim/simulation_fields.h"

#include <cmath>

#include "chaintune/core/error.h"

namespace chaintune::sim {

namespace {

using Kind = SimulationField::Kind;
constexpr double kInf = INFINITY;

// A number as a study file would write it: 1e-9, 1e6, 0.001 (shortest, exponents without
// padding).
std::string plain(double x) {
  std::string s = format_number(x);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exponent = s.substr(e + 1);
  const bool negative = exponent[0] == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  return s.substr(0, e + 1) + (negative ? "-" : "") + exponent;
}

template <typename E>
double index_of(E e) {
  return static_cast<double>(static_cast<int>(e));
}

// Static tables (no allocation: the list is read inside validate(), which runs per study).
constexpr std::string_view kModes[] = {"sampled", "continuous"};
constexpr std::string_view kIntegrators[] = {"rk4", "dopri5", "rk78"};
constexpr std::string_view kSignEstimates[] = {"oracle", "remark7"};
constexpr std::string_view kFilterSigns[] = {"explicit", "implicit"};
constexpr std::string_view kEngines[] = {"auto", "scalar", "lanes"};

std::span<const SimulationField> fields() {
  static const SimulationField list[] = {
      {"horizon", "s", Kind::kNumber, 0.0, kInf, true, true, {},
       "a whole number of control periods, at most 1e8 of them", "simulated time `T_end`",
       [](const SimulationOptions& o) { return o.horizon; }, [](SimulationOptions& o, double x) { o.horizon = x; }},
      {"control_period", "s", Kind::kNumber, 0.0, kInf, true, true, {}, "",
       "sampling period theta of the digital controller (zero-order hold); in `continuous` mode the base step",
       [](const SimulationOptions& o) { return o.control_period; },
       [](SimulationOptions& o, double x) { o.control_period = x; }},
      {"mode", "", Kind::kChoice, 0, 0, false, false, kModes, "",
       "sampled-data loop, or the idealised continuous-time law inside the right-hand side (fixed-step RK4)",
       [](const SimulationOptions& o) { return index_of(o.mode); },
       [](SimulationOptions& o, double x) { o.mode = static_cast<Mode>(static_cast<int>(x)); }},
      {"integrator", "", Kind::kChoice, 0, 0, false, false, kIntegrators, "",
       "plant integrator between samples (sampled mode): fixed-step RK4, or Boost.Odeint's controlled "
       "Dormand-Prince 5 / Fehlberg 7(8)",
       [](const SimulationOptions& o) { return index_of(o.integrator); },
       [](SimulationOptions& o, double x) { o.integrator = static_cast<Integrator>(static_cast<int>(x)); }},
      {"substeps", "", Kind::kInteger, 1, 10000, false, false, {}, "periods x substeps <= 1e9",
       "RK4 steps per control period (also in continuous mode)",
       [](const SimulationOptions& o) { return static_cast<double>(o.substeps); },
       [](SimulationOptions& o, double x) { o.substeps = static_cast<int>(x); }},
      {"abs_tol", "", Kind::kNumber, kMinTolerance, kInf, false, true, {}, "",
       "absolute error tolerance of `dopri5` / `rk78` (below 1e-14 double precision cannot deliver it)",
       [](const SimulationOptions& o) { return o.abs_tol; }, [](SimulationOptions& o, double x) { o.abs_tol = x; }},
      {"rel_tol", "", Kind::kNumber, kMinTolerance, kInf, false, true, {}, "",
       "relative error tolerance of `dopri5` / `rk78`",
       [](const SimulationOptions& o) { return o.rel_tol; }, [](SimulationOptions& o, double x) { o.rel_tol = x; }},
      {"max_step", "s", Kind::kNumber, 0.0, kInf, false, true, {}, "periods x period / max_step <= 1e9",
       "step cap of `dopri5` / `rk78`; 0 = the control period",
       [](const SimulationOptions& o) { return o.max_step; }, [](SimulationOptions& o, double x) { o.max_step = x; }},
      {"sign_estimate", "", Kind::kChoice, 0, 0, false, false, kSignEstimates, "",
       "`sgn(eps_i)` from the exact `eps_i = tau_ir + d_i` (needs the disturbance), or Remark 7's estimate from "
       "sampled velocities; `continuous` mode needs `\"oracle\"`",
       [](const SimulationOptions& o) { return index_of(o.sign_estimate); },
       [](SimulationOptions& o, double x) { o.sign_estimate = static_cast<control::SignEstimate>(static_cast<int>(x)); }},
      {"filter_sign", "", Kind::kChoice, 0, 0, false, false, kFilterSigns, "",
       "discretisation of the sign in the filters (16)-(17), see [simulation.md](simulation.md)",
       [](const SimulationOptions& o) { return index_of(o.filter_sign); },
       [](SimulationOptions& o, double x) { o.filter_sign = static_cast<control::FilterSign>(static_cast<int>(x)); }},
      {"log_decimation", "", Kind::kInteger, 1, 1000000, false, false, {}, "",
       "one `trajectory.csv` row every this many samples (the last sample is always logged)",
       [](const SimulationOptions& o) { return static_cast<double>(o.log_decimation); },
       [](SimulationOptions& o, double x) { o.log_decimation = static_cast<int>(x); }},
      {"divergence_limit", "", Kind::kNumber, 0.0, kInf, true, true, {}, "",
       "a state component beyond this (or not finite) ends the run as `diverged`",
       [](const SimulationOptions& o) { return o.divergence_limit; },
       [](SimulationOptions& o, double x) { o.divergence_limit = x; }},
      {"engine", "", Kind::kChoice, 0, 0, false, false, kEngines, "",
       "which engine runs the study: `auto` the lanes engine ([simulation.md](simulation.md#lanes-engine)) for the "
       "runs of a batch (Monte Carlo, tune, sweep, verify) when it can take them, the scalar path for a run alone "
       "(`simulate`) and otherwise; `scalar` always the scalar path (the reference); `lanes` always the lanes, "
       "refused at load for a study they cannot run. A Monte Carlo or tuning `worst/k.toml` is written with the "
       "engine its row ran on",
       [](const SimulationOptions& o) { return index_of(o.engine); },
       [](SimulationOptions& o, double x) { o.engine = static_cast<Engine>(static_cast<int>(x)); }},
  };
  return list;
}

}  // namespace

bool SimulationField::contains(double x) const {
  if (kind == Kind::kChoice) return x >= 0 && x < static_cast<double>(choices.size()) && x == std::floor(x);
  if (!std::isfinite(x)) return false;
  if (kind == Kind::kInteger && x != std::floor(x)) return false;
  return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

std::string SimulationField::domain() const {
  if (kind == Kind::kChoice) {
    std::string s;
    for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : "\"") + std::string(choices[i]) + "\"";
    return s;
  }
  if (kind == Kind::kInteger)
    return "integer " + std::to_string(static_cast<long>(lo)) + ".." + std::to_string(static_cast<long>(hi));
  if (std::isfinite(hi)) return std::string(lo_open ? "(" : "[") + plain(lo) + ", " + plain(hi) + (hi_open ? ")" : "]");
  return std::string(lo_open ? "> " : ">= ") + plain(lo);
}

std::string SimulationField::default_text() const {
  const double x = get(SimulationOptions{});
  if (kind == Kind::kChoice) return "\"" + std::string(choices[static_cast<std::size_t>(x)]) + "\"";
  return plain(x);
}

std::span<const SimulationField> simulation_fields() { return fields(); }

std::string simulation_fields_markdown() {
  std::string md = "| key | unit | default | domain | meaning |\n|---|---|---|---|---|\n";
  for (const SimulationField& f : fields()) {
    std::string domain = f.domain();
    if (!f.note.empty()) domain += "; " + std::string(f.note);
    md += "| `" + std::string(f.key) + "` | " + (f.unit.empty() ? "" : std::string(f.unit) + " ") + "| `" +
          f.default_text() + "` | " + domain + " | " + std::string(f.meaning) + " |\n";
  }
  return md;
}

}  // namespace chaintune::sim
