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

// Printed values are decimals of printed fractions: equal within this relative accuracy.
constexpr double kPrintedTolerance = 1e-6;


double max_rel_dev(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    d = std::max(d, std::fabs(a[i] - b[i]) / std::max(1.0, std::fabs(b[i])));
  return d;
}

// A printed vector against what (7) gives: the largest relative deviation, within
// kPrintedTolerance, and the same length.
Check compare_printed(const char* id, int subsystem, const std::vector<double>& printed,
                      const std::vector<double>& relation7) {
  Check c{id, Kind::kPrinted, subsystem, "(7)"};
  const double dev = max_rel_dev(printed, relation7);
  c.status = pass_if(printed.size() == relation7.size() && dev <= kPrintedTolerance);
  c.value = dev;
  c.bound = kPrintedTolerance;
  c.relation = "<=";
  return c;
}

}  // namespace

std::vector<Check> printed_checks(const sim::Study& s, const PrintedParameters& p) {
  std::vector<Check> out;
  const double k = s.gains.k();
  char kb[96];
  if (s.gains.has_pq())
    std::snprintf(kb, sizeof kb, "k = %.6g (p/q - 1 with p = %ld, q = %ld)", k, s.gains.p(), s.gains.q());
  else
    std::snprintf(kb, sizeof kb, "k = %.6g", k);
  const std::string kstr = kb;
  if (p.alpha) {
    Check c{"printed.alpha_as_k", Kind::kPrinted, std::nullopt, "(7), Lemma 4"};
    const bool ok = *p.alpha > -1.0 && *p.alpha < 0.0;
    c.status = pass_if(ok);
    c.value = *p.alpha;
    c.relation = "in (-1, 0)";
    char b[400];
    std::snprintf(b, sizeof b, "printed alpha = %.6g %s the degree k of Lemma 4 (needs -1 < k < 0); the study uses %s",
                  *p.alpha, ok ? "can be" : "cannot be", kstr.c_str());
    c.detail = b;
    out.push_back(c);
  }
  for (int i = 1; i <= 2; ++i) {
    const PrintedSubsystem& ps = i == 1 ? p.sub1 : p.sub2;
    const control::SubsystemGains& g = s.subsystem(i);
    const std::size_t n = g.l.size();
    if (!ps.r.empty()) {
      const auto r = control::Lemma4Chain::weights(n, k);
      Check c = compare_printed("printed.r", i, ps.r, r);
      c.detail = "printed r = " + list(ps.r) + (c.status == Status::kPass ? " agrees with" : " contradicts") +
                 " r_{i+1} = r_i + k = " + list(r) + " for " + kstr +
                 (c.status == Status::kPass ? "" : "; the study uses the weights of (7), which the law (8) is homogeneous in");
      out.push_back(c);
    }
    if (ps.beta.size() >= 1 && ps.r.size() >= 2) {
      Check c{"printed.beta0_equals_r2", Kind::kPrinted, i, "(7): beta_0 = r_2"};
      const double dev = std::fabs(ps.beta[0] - ps.r[1]) / std::max(1.0, std::fabs(ps.r[1]));
      c.status = pass_if(dev <= kPrintedTolerance);
      c.value = ps.beta[0];
      c.bound = ps.r[1];
      c.relation = "=";
      char b[200];
      std::snprintf(b, sizeof b, "printed beta0 = %.6g and printed r2 = %.6g %s each other", ps.beta[0],
                    ps.r[1], c.status == Status::kPass ? "agree with" : "contradict");
      c.detail = b;
      out.push_back(c);
    }
    if (!ps.beta.empty()) {
      const auto beta7 = control::Lemma4Chain::beta_from_relation(n, k);
      Check c = compare_printed("printed.beta_relation", i, ps.beta, beta7);
      c.detail = "printed beta = " + list(ps.beta) +
                 (c.status == Status::kPass ? " agrees with" : " contradicts") + " (7), which gives " +
                 list(beta7) + " for " + kstr + "; the study uses " + list(s.gains.beta(i)) +
                 (g.beta ? " (given)" : " (from (7), the relation Lemma 4's Lyapunov proof needs)");
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace chaintune::verify
