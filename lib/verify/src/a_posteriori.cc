#include <algorithm>
#include <cmath>
#include <cstdio>

#include "chaintune/sim/batch.h"
#include "chaintune/sim/lanes.h"
#include "chaintune/verify/verifier.h"
#include "format.h"

namespace chaintune::verify {

using detail::fmt;
using detail::list;

namespace {

// A residual band that shrinks by at least this factor when the period halves is explained
// by sampling (sampled switching leaves a band that scales with the period).
constexpr double kBandShrinkFactor = 1.5;


std::string corner_label(int mask) {
  std::string s = "corner (";
  for (int j = 0; j < 5; ++j) s += std::string(j ? "," : "") + ((mask >> j) & 1 ? "+" : "-");
  return s + ")";
}


}  // namespace

std::vector<LabelledRun> posterior_runs(const sim::Study& study, const Options& o,
                                        const Progress& progress, const Stop& stop) {
  std::vector<std::pair<std::string, sim::Study>> plan;
  plan.emplace_back("nominal", study);
  const auto& h = o.initial_half_width;
  if (std::any_of(h.begin(), h.end(), [](double x) { return x > 0.0; })) {
    for (int mask = 0; mask < 32; ++mask) {
      sim::Study s = study;
      double* z[5] = {&s.initial.e1, &s.initial.ut1, &s.initial.e2, &s.initial.xt3, &s.initial.ut2};
      for (int j = 0; j < 5; ++j) *z[j] += ((mask >> j) & 1 ? 1.0 : -1.0) * h[j];
      plan.emplace_back(corner_label(mask), s);
    }
  }
  if (o.disturbance_extremes) {
    const double b1 = study.d1.sup_abs(), b2 = study.d2.sup_abs();
    for (int mask = 0; mask < 4; ++mask) {
      sim::Study s = study;
      const double s1 = mask & 1 ? 1.0 : -1.0, s2 = mask & 2 ? 1.0 : -1.0;
      s.d1 = model::Disturbance(model::ConstantDisturbance{s1 * b1});
      s.d2 = model::Disturbance(model::ConstantDisturbance{s2 * b2});
      plan.emplace_back(std::string("d = (") + (s1 > 0 ? "+" : "-") + "sup|d1|, " +
                            (s2 > 0 ? "+" : "-") + "sup|d2|)",
                        s);
    }
    // Slope-limited at the stated bounds: a triangle wave sweeping +-sup|d| at rate sup|d'|.
    sim::Study s = study;
    bool any = false;
    for (int i = 0; i < 2; ++i) {
      const model::Disturbance& d = i == 0 ? study.d1 : study.d2;
      if (!(d.sup_abs() > 0.0 && d.sup_rate() > 0.0)) continue;
      (i == 0 ? s.d1 : s.d2) =
          model::triangle_wave(d.sup_abs(), d.sup_rate(), study.simulation.horizon);
      any = true;
    }
    if (any) plan.emplace_back("d slope-limited at the stated bounds", s);
  }

  // The runs in batches of sim::simulate_batch (across cores), with progress after each batch.
  constexpr std::size_t kBatch = 8;
  std::vector<LabelledRun> runs;
  const int total = static_cast<int>(plan.size());
  sim::BatchOptions batch;
  if (stop) batch.progress = [&stop](double) { return !stop(); };
  for (std::size_t b = 0; b < plan.size(); b += kBatch) {
    if (stop && stop()) break;
    std::vector<sim::Study> studies;
    for (std::size_t j = b; j < std::min(plan.size(), b + kBatch); ++j) studies.push_back(plan[j].second);
    const std::vector<sim::RunSummary> summaries = sim::simulate_batch(studies, batch);
    for (std::size_t j = 0; j < summaries.size(); ++j)
      runs.push_back({plan[b + j].first, plan[b + j].second, summaries[j]});
    if (progress) progress("a posteriori runs", static_cast<int>(runs.size()), total);
  }
  return runs;
}

std::vector<Check> a_posteriori_checks(const sim::Study& study, const std::vector<LabelledRun>& runs,
                                       bool residual_band, const Stop& stop) {
  std::vector<Check> out;
  if (runs.empty()) return out;
  const double theta = study.simulation.control_period;
  const std::string count = std::to_string(runs.size()) + " run" + (runs.size() > 1 ? "s" : "");

  for (int i = 1; i <= 2; ++i) {
    const control::SubsystemGains& g = study.subsystem(i);
    const std::size_t si = static_cast<std::size_t>(i - 1);
    {
      Check c{"theorem5.a_b_aposteriori", Kind::kAPosteriori, i, i == 1 ? "(27)" : "(32)"};
      double worst = -1.0;
      std::string where;
      for (const auto& r : runs) {
        const double v = g.b * r.summary.sub[si].max_abs_tau_r;
        if (v > worst) {
          worst = v;
          where = r.label;
        }
      }
      c.status = pass_if(worst <= g.a_b);
      c.value = worst;
      c.bound = g.a_b;
      c.relation = "<=";
      c.detail = "max_t b_" + std::to_string(i) + " |tau_" + std::to_string(i) + "r| over " + count +
                 fmt(" = %.6g (worst: ", worst) + where + ")" +
                 (c.status == Status::kPass ? "" : ": exceeds a_b, so (27)/(32) and the reaching bound (28)/(33) are not guaranteed");
      out.push_back(c);
    }
    {
      Check c{"theorem5.reaching_time", Kind::kAPosteriori, i, i == 1 ? "(28)" : "(33)"};
      // Measured reaching time against |eps_i(0)| / delta_i, plus one period (detection at
      // samples). The worst run is the one that uses the largest fraction of its bound.
      double worst_fraction = -1.0;
      std::string where, what;
      for (const auto& r : runs) {
        const auto& m = r.summary.sub[si];
        const double bound = m.eps0 / g.delta + theta;
        const double fraction = m.reaching_time ? *m.reaching_time / bound : INFINITY;
        if (fraction > worst_fraction) {
          worst_fraction = fraction;
          where = r.label;
          what = m.reaching_time ? fmt("reached at %.6g s, bound |eps(0)|/delta = %.6g s", *m.reaching_time, bound - theta)
                                 : std::string("never reached the sliding band");
          c.value = m.reaching_time ? std::optional<double>(*m.reaching_time) : std::nullopt;
          c.bound = bound;
        }
      }
      c.status = pass_if(worst_fraction <= 1.0);
      c.relation = "<=";
      c.detail = "worst of " + count + ": " + where + ", " + what;
      out.push_back(c);
    }
    {
      Check c{"theorem5.reaching_rate", Kind::kAPosteriori, i, i == 1 ? "(28)" : "(33)"};
      // |eps(t)| <= |eps(0)| - delta t until the band; slack: one period of switching, theta K.
      const double slack = theta * g.K();
      double worst = INFINITY;
      std::string where;
      for (const auto& r : runs) {
        if (r.summary.sub[si].reaching_margin < worst) {
          worst = r.summary.sub[si].reaching_margin;
          where = r.label;
        }
      }
      c.status = pass_if(worst >= -slack);
      c.value = worst;
      c.bound = -slack;
      c.relation = ">=";
      c.detail = worst < 0.0 ? "min_t (|eps(0)| - delta t - |eps(t)|) before reaching" +
                                   fmt(" = %.3g (worst: ", worst) + where +
                                   fmt("); slack one period theta K = %.3g", slack)
                             : "|eps(t)| never rose above |eps(0)| - delta t before reaching, in any run";
      out.push_back(c);
    }
    {
      Check c{"theorem5.finite_time_settling", Kind::kAPosteriori, i, "Theorem 5 (T = T1 + T2)"};
      double worst = 0.0;
      std::string unsettled, where;
      int n_unsettled = 0;
      for (const auto& r : runs) {
        const auto& m = r.summary.sub[si];
        if (!m.settling_time || r.summary.diverged) {
          if (n_unsettled++ == 0)
            unsettled = r.label + (r.summary.diverged ? " (diverged)" : fmt(" (residual band %.3g)", m.residual_band));
        } else if (*m.settling_time > worst) {
          worst = *m.settling_time;
          where = r.label;
        }
      }
      c.status = pass_if(n_unsettled == 0);
      if (n_unsettled == 0) c.value = worst;
      c.bound = study.simulation.horizon;
      c.relation = "<=";
      c.detail = n_unsettled == 0
                     ? fmt("settled in every run within tolerance %.3g; slowest %.6g s (", study.metrics.tolerance, worst) + where + ")"
                     : std::to_string(n_unsettled) + " of " + count + " did not settle within the horizon, e.g. " + unsettled;
      out.push_back(c);
    }
  }
  {
    Check c{"theorem5.settling_order", Kind::kAPosteriori, std::nullopt, "proof of Theorem 5"};
    int both = 0, ordered = 0;
    for (const auto& r : runs) {
      const auto& a = r.summary.sub[0].settling_time;
      const auto& b = r.summary.sub[1].settling_time;
      if (a && b) {
        ++both;
        if (*b >= *a) ++ordered;
      }
    }
    c.status = Status::kInfo;
    c.value = both;
    c.detail = std::to_string(ordered) + " of " + std::to_string(both) +
               " runs where both settled had subsystem 2 settle after subsystem 1 (the proof's order)";
    out.push_back(c);
  }
  if (!residual_band || (stop && stop())) return out;
  sim::RunControl control;
  if (stop) control.progress = [&stop](double) { return !stop(); };
  // Residual band of `study` itself: does it shrink with the period, as sampling chatter does?
  // (Its run at the period is the one labelled nominal when the runs hold it.)
  const auto nominal = std::find_if(runs.begin(), runs.end(),
                                    [](const LabelledRun& r) { return r.label == "nominal"; });
  const sim::RunSummary coarse = nominal != runs.end() ? nominal->summary : sim::simulate_as_in_batch(study, control);
  sim::Study half = study;
  half.simulation.control_period = theta / 2.0;
  const sim::RunSummary fine = sim::simulate_as_in_batch(half, control);
  for (int i = 1; i <= 2; ++i) {
    const std::size_t si = static_cast<std::size_t>(i - 1);
    const double band = coarse.sub[si].residual_band;
    const double band_half = fine.sub[si].residual_band;
    Check c{"theorem5.residual_band", Kind::kAPosteriori, i, "docs/model.md section 9"};
    c.value = band;
    c.bound = study.metrics.tolerance;
    c.relation = "<=";
    const bool inside = band <= study.metrics.tolerance;
    const bool shrinks = band_half > 0.0 ? band / band_half >= kBandShrinkFactor : band == 0.0;
    // Cannot fail: a band that neither fits nor shrinks is a warning (the settling checks
    // above decide the verdict), so the explained cases are information.
    c.status = inside || shrinks ? Status::kInfo : Status::kWarn;
    c.detail = fmt("residual band %.3g at the period, %.3g at half of it", band, band_half) +
               (inside ? ": inside the tolerance"
                       : shrinks ? ": shrinks with the period, as sampled switching does"
                                 : ": does not shrink with the period, so sampling does not explain it "
                                   "(an oscillation still decaying, or a disturbance not cancelled)");
    out.push_back(c);
  }
  return out;
}

}  // namespace chaintune::verify
