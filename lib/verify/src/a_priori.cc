#include <algorithm>
#include <cmath>
#include <cstdio>

#include "chaintune/control/lemma4.h"
#include "chaintune/verify/verifier.h"
#include "format.h"

namespace chaintune::verify {

using detail::fmt;
using detail::list;

namespace {

// beta given explicitly must satisfy (7) to this relative accuracy.
constexpr double kBetaRelationTolerance = 1e-9;




}  // namespace

std::vector<Check> a_priori_checks(const sim::Study& s) {
  std::vector<Check> out;
  const double k = s.gains.k();
  auto add = [&out](Check c) {
    c.kind = Kind::kAPriori;
    out.push_back(std::move(c));
  };

  {
    Check c{"lemma4.k_range", Kind::kAPriori, std::nullopt, "(7), Lemma 4"};
    c.status = pass_if(k > -1.0 && k < 0.0);
    c.value = k;
    c.bound = 0.0;
    c.relation = "in (-1, 0)";
    c.detail = k == 0.0 ? "k = 0 is the linear limit: exponential, not finite-time, convergence"
                        : fmt("k = %.6g; Lemma 4 needs -1 < k < 0 for finite-time convergence", k);
    add(c);
  }
  {
    Check c{"lemma4.pq_odd", Kind::kAPriori, std::nullopt, "Lemma 4"};
    if (s.gains.has_pq()) {
      const long p = s.gains.p(), q = s.gains.q();
      const bool odd = p % 2 == 1 && q % 2 == 1;
      c.status = pass_if(odd && p < q);
      c.value = static_cast<double>(p) / static_cast<double>(q);
      c.detail = "p = " + std::to_string(p) + ", q = " + std::to_string(q) +
                 (!odd      ? ": Lemma 4 needs odd p, q"
                  : p >= q  ? " are odd, but Lemma 4 needs p < q (p = q gives k = 0)"
                            : " are odd") +
                 ", k = p/q - 1";
    } else {
      c.status = Status::kInfo;
      c.detail = "k given directly (not as odd p/q); sig(x)^a makes any real exponent valid";
    }
    add(c);
  }

  const model::TargetBounds tb = s.target_bounds();
  for (int i = 1; i <= 2; ++i) {
    const control::SubsystemGains& g = s.subsystem(i);
    const std::size_t n = g.l.size();
    const auto r = control::Lemma4Chain::weights(n, k);
    {
      Check c{"lemma4.r_positive", Kind::kAPriori, i, "(7)"};
      const double rmin = *std::min_element(r.begin(), r.end());
      c.status = pass_if(rmin > -k);
      c.value = rmin;
      c.bound = -k;
      c.relation = ">";
      c.detail = "r = " + list(r) + (rmin > -k ? " all > -k" : ": needs every r_i > -k") +
                 fmt(" = %.6g", -k);
      add(c);
    }
    {
      Check c{"lemma4.beta_relation", Kind::kAPriori, i, "(7)"};
      const auto beta7 = control::Lemma4Chain::beta_from_relation(n, k);
      if (g.beta) {
        const std::vector<double>& beta = *g.beta;
        double dev = 0.0;
        for (std::size_t j = 0; j < std::min(n, beta.size()); ++j)
          dev = std::max(dev, std::fabs(beta[j] - beta7[j]) / std::max(1.0, std::fabs(beta7[j])));
        if (beta.size() != n) dev = INFINITY;
        c.status = pass_if(dev <= kBetaRelationTolerance);
        c.value = dev;
        c.bound = kBetaRelationTolerance;
        c.relation = "<=";
        c.detail = "beta = " + list(beta) + (c.status == Status::kPass ? " satisfies" : " contradicts") +
                   " (7), which gives " + list(beta7) +
                   (c.status == Status::kPass ? "" : "; the law stays homogeneous, but the Lyapunov proof of Lemma 4 does not cover it");
      } else {
        c.status = Status::kInfo;  // cannot fail: derived from (7) for the current k
        c.detail = "beta from (7): " + list(beta7);
      }
      add(c);
    }
    {
      Check c{"lemma4.gains_positive", Kind::kAPriori, i, "Lemma 4"};
      const double lmin = *std::min_element(g.l.begin(), g.l.end());
      c.status = pass_if(lmin > 0.0);
      c.value = lmin;
      c.bound = 0.0;
      c.relation = ">";
      c.detail = "l = " + list(g.l) + (lmin > 0 ? "" : ": Lemma 4 needs l_i > 0");
      add(c);
    }
    {
      Check c{"theorem5.filter_gains_positive", Kind::kAPriori, i, "Theorem 5, (16), (17)"};
      const double m = std::min({g.b, g.a_b, g.a_c, g.delta});
      c.status = pass_if(m > 0.0);
      c.value = m;
      c.bound = 0.0;
      c.relation = ">";
      c.detail = fmt("b = %.6g, a_b = %.6g, a_c = %.6g, delta = %.6g", g.b, g.a_b, g.a_c, g.delta);
      add(c);
    }
    const model::Disturbance& d = i == 1 ? s.d1 : s.d2;
    {
      Check c{"theorem5.a_c_covers_disturbance_rate", Kind::kAPriori, i,
              i == 1 ? "Assumption 1 (4), (24)" : "Assumption 1 (4), proof of (29), (32)"};
      double rate;
      if (i == 1) {
        rate = d.sup_rate();
        c.detail = "sup|d1'| = " + fmt("%.6g", rate) + " (stated by the " + std::string(d.type_name()) +
                   " disturbance) against a_1c = " + fmt("%.6g", g.a_c);
      } else {
        // Subsystem 2 sees f1 d2: |(f1 d2)'| <= sup|f1| sup|d2'| + sup|f1'| sup|d2|.
        rate = tb.sup_abs_f1 * d.sup_rate() + tb.sup_abs_df1 * d.sup_abs();
        c.detail = fmt("sup|(f1 d2)'| <= sup|f1| sup|d2'| + sup|f1'| sup|d2| = %.6g * %.6g + %.6g * ",
                       tb.sup_abs_f1, d.sup_rate(), tb.sup_abs_df1) +
                   fmt("%.6g = %.6g against a_2c = %.6g", d.sup_abs(), rate, g.a_c);
      }
      c.status = pass_if(rate <= g.a_c);
      c.value = rate;
      c.bound = g.a_c;
      c.relation = "<=";
      add(c);
    }
    {
      Check c{"theorem5.a_b_covers_sliding_disturbance", Kind::kAPriori, i,
              i == 1 ? "(22), (27)" : "(31), (32)"};
      // On the sliding surface tau_ir = -d_i (sub 2: -f1 d2), so b_i sup|d_i| <= a_ib is necessary.
      const double dmax = i == 1 ? d.sup_abs() : tb.sup_abs_f1 * d.sup_abs();
      const double v = g.b * dmax;
      c.status = pass_if(v <= g.a_b);
      c.value = v;
      c.bound = g.a_b;
      c.relation = "<=";
      c.detail = (i == 1 ? fmt("on the surface tau_1r = -d1: b_1 sup|d1| = %.6g * %.6g = %.6g", g.b, dmax, v)
                         : fmt("on the surface tau_2r = -f1 d2: b_2 sup|f1 d2| = %.6g * %.6g = %.6g", g.b, dmax, v)) +
                 " against a_" + std::to_string(i) + "b = " + fmt("%.6g", g.a_b) +
                 (v <= g.a_b ? "" : ": the filter cannot hold the sliding surface (necessary condition)");
      add(c);
    }
    {
      Check c{"theorem5.a_b_certified_a_priori", Kind::kAPriori, i, i == 1 ? "(26), (27)" : "(32)"};
      c.status = Status::kInfo;
      c.value = g.K();
      c.bound = g.a_b;
      c.detail = "cannot be certified from the parameters: the filter only bounds |tau_" +
                 std::to_string(i) + "r| < K/b = " + fmt("%.6g, so b c can reach K = a_c + a_b + delta = %.6g > a_b = %.6g; checked on the runs "
                     "(theorem5.a_b_aposteriori)", g.K() / g.b, g.K(), g.a_b);
      add(c);
    }
  }
  {
    Check c{"assumption2.f1_nonzero", Kind::kAPriori, std::nullopt, "Assumption 2"};
    c.status = pass_if(tb.inf_abs_f1 > 0.0);
    c.value = tb.inf_abs_f1;
    c.bound = 0.0;
    c.relation = ">";
    c.detail = fmt("inf |f1| = %.6g at t = %.6g s on [0, %.6g] s (tau2 divides by f1); load-time margin %.6g",
                   tb.inf_abs_f1, tb.t_inf_abs_f1, s.simulation.horizon, s.f1_margin);
    add(c);
  }
  {
    Check c{"assumption2.f2_nonzero", Kind::kAPriori, std::nullopt, "Assumption 2 (as printed)"};
    c.status = Status::kInfo;
    c.value = tb.inf_abs_f2;
    c.detail = tb.inf_abs_f2 > 0.0
                   ? fmt("inf |f2| = %.6g", tb.inf_abs_f2)
                   : "f2 reaches zero; the printed Assumption 2 asks f2 != 0, but the design never "
                     "divides by f2: reported, not failed";
    add(c);
  }
  {
    Check c{"assumption2.derivatives_available", Kind::kAPriori, std::nullopt, "Assumption 2"};
    c.status = Status::kInfo;  // cannot fail: every target type provides f' and f
    c.detail = "f', f'' come from the " + std::string(s.target.type_name()) + " target model" +
               (s.target.type_name() == "csv" ? " (quintic spline: f'' continuous)" : " (exact)");
    add(c);
  }
  return out;
}

}  // namespace chaintune::verify
