#include "chaintune/control/gains.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "chaintune/control/lemma4.h"
#include "chaintune/core/error.h"

namespace chaintune::control {

namespace {

// k must exceed this so that every weight r_i = 1 + (i-1) k of the 3-chain is positive and the
// exponents of (8) exist (Lemma 4 asks more, r_i > -k, which the verifier reports).
constexpr double kMinK = -0.5;

std::string sub_key(int i, std::string_view field) {
  return "controller.sub" + std::to_string(i) + "." + std::string(field);
}

void require_length(const std::vector<double>& v, std::size_t n, const std::string& key) {
  if (v.size() != n)
    throw InputError({"", 0, key}, std::to_string(n) + " entries",
                     std::to_string(v.size()) + " entries");
}

}  // namespace

std::span<const Field<SubsystemGains>> subsystem_fields() {
  using O = SubsystemGains;
  static const Field<O> list[] = {
      field<&O::l>({.key = "l", .lo = 0.0, .lo_open = true, .size = -1, .size_like = "l",
                    .meaning = "Lemma 4 gains `l_1..l_n` (8)"}),
      field<&O::beta>({.key = "beta", .lo = 0.0, .lo_open = true, .size = -1,
                       .size_like = "l", .optional = true, .meaning = "`beta_0..beta_{n-1}`; absent = relation (7)",
                       .default_doc = "from (7)"}),
      field<&O::b>({.key = "b", .unit = "1/s", .lo = 0.0, .lo_open = true, .meaning = "filter pole `b_i` (16), (17)"}),
      field<&O::a_b>({.key = "a_b", .lo = 0.0, .lo_open = true,
                      .meaning = "`a_ib`, meant to cover `b_i sup\\|tau_ir\\|` (27), (32)"}),
      field<&O::a_c>({.key = "a_c", .lo = 0.0, .lo_open = true,
                      .meaning = "`a_ic`, meant to cover `sup\\|d_i'\\|` (4) (`sup\\|(f1 d2)'\\|` for sub2)"}),
      field<&O::delta>({.key = "delta", .lo = 0.0, .lo_open = true, .meaning = "reaching rate `delta_i` (28), (33)"}),
  };
  return list;
}

namespace {

// "l2" -> index 1 of l (1-based as l_i); "beta0" -> index 0 of beta (0-based as beta_i).
std::optional<std::size_t> indexed(std::string_view field, std::string_view stem, int base) {
  if (field.substr(0, stem.size()) != stem) return std::nullopt;
  const std::string_view digits = field.substr(stem.size());
  // Plain digits only: no sign, no leading zero ("l01" is not l1).
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string_view::npos ||
      (digits.size() > 1 && digits[0] == '0'))
    return std::nullopt;
  int index = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || index < base)
    return std::nullopt;
  return static_cast<std::size_t>(index - base);
}
int first_index(std::string_view key) { return key == "beta" ? 0 : 1; }

// Where a flat name ("sub2.l3", "sub1.b") sits: a subsystem, its field of subsystem_fields()
// (a scalar by its key, an entry of an array by its key and index) and the entry.
struct Place {
  int sub = 0;
  const Field<SubsystemGains>* field = nullptr;
  std::size_t entry = 0;
};
std::optional<Place> place(const Theorem5Gains& g, std::string_view name) {
  if (name.size() < 6 || name.substr(0, 3) != "sub" || name[4] != '.') return std::nullopt;
  if (name[3] != '1' && name[3] != '2') return std::nullopt;
  const int i = name[3] - '0';
  const std::string_view rest = name.substr(5);
  for (const Field<SubsystemGains>& f : subsystem_fields()) {
    if (f.kind != FieldSpec::Kind::kNumbers) {
      if (rest == f.key) return Place{i, &f, 0};
    } else if (const auto j = indexed(rest, f.key, first_index(f.key)); j && *j < f.get(g.subsystem(i)).x.size()) {
      return Place{i, &f, *j};  // an entry the gains have (an absent beta has none)
    }
  }
  return std::nullopt;
}

}  // namespace

Theorem5Gains Theorem5Gains::paper() {
  Theorem5Gains g;
  g.set_pq(5, 7);  // k = -2/7
  g.sub1 = {{1.0, 1.0}, std::nullopt, 2.2, 0.3, 0.5, 1.0};
  g.sub2 = {{1.0, 1.0, 1.0}, std::nullopt, 1.0, 0.7, 1.3, 1.0};
  return g;
}

void Theorem5Gains::set_k(double k) {
  k_ = k;
  p_ = q_ = 0;
}

void Theorem5Gains::set_pq(long p, long q) {
  if (p < 1) throw InputError({"", 0, "controller.p"}, "an integer >= 1", std::to_string(p));
  if (q < 1) throw InputError({"", 0, "controller.q"}, "an integer >= 1", std::to_string(q));
  p_ = p;
  q_ = q;
  k_ = static_cast<double>(p) / static_cast<double>(q) - 1.0;
}

std::vector<double> Theorem5Gains::beta(int i) const {
  const SubsystemGains& s = subsystem(i);
  return s.beta ? *s.beta : Lemma4Chain::beta_from_relation(s.l.size(), k_);
}

std::span<const Field<DegreeKeys>> degree_fields() {
  using O = DegreeKeys;
  static const Field<O> list[] = {
      field<&O::k>({.key = "k", .lo = kMinK, .hi = 0.0, .lo_open = true,
                    .note = "not with `p`, `q`",
                    .meaning = "homogeneity degree of both chains (7); `0` is the linear limit (beta = 1)",
                    .default_doc = "`-2/7` (`p = 5`, `q = 7`)"}),
      field<&O::p>({.key = "p", .lo = 1, .hi = 1000001, .note = "`p <= q`, `p/q - 1` in `k`'s domain; with `q`",
                    .meaning = "`k = p/q - 1` (Lemma 4)", .default_doc = "`5`",
                    .accepts = [](const FieldValue& v) { return v.n % 2 != 0; },
                    .expected = "an odd integer in [1, 1000001]"}),
      field<&O::q>({.key = "q", .lo = 1, .hi = 1000001, .note = "with `p`", .meaning = "`k = p/q - 1` (Lemma 4)",
                    .default_doc = "`7`", .accepts = [](const FieldValue& v) { return v.n % 2 != 0; },
                    .expected = "an odd integer in [1, 1000001]"}),
  };
  return list;
}

DegreeKeys degree_keys(const Theorem5Gains& g) {
  if (g.has_pq()) return {std::nullopt, g.p(), g.q()};
  return {g.k(), std::nullopt, std::nullopt};
}

void set_degree(Theorem5Gains& g, const DegreeKeys& d) {
  check_fields(degree_fields(), d, "controller");
  const bool pq = d.p || d.q;
  if (pq && d.k) throw InputError({"", 0, "controller.k"}, "either k or p, q (k = p/q - 1), not both", "both");
  if (d.k) {
    g.set_k(*d.k);
    return;
  }
  if (!pq) return;
  if (!d.p || !d.q)
    throw InputError({"", 0, d.p ? "controller.q" : "controller.p"}, "p and q together", "only one of them");
  if (*d.p > *d.q)
    throw InputError({"", 0, "controller.p"}, "p <= q (so that k = p/q - 1 <= 0)",
                     std::to_string(*d.p) + " > " + std::to_string(*d.q));
  const double k = static_cast<double>(*d.p) / static_cast<double>(*d.q) - 1.0;
  if (!Theorem5Gains::k_domain().contains(k))
    throw InputError({"", 0, "controller.p"}, "p, q such that k = p/q - 1 is " + Theorem5Gains::k_domain().expected_number(),
                     std::to_string(*d.p) + "/" + std::to_string(*d.q) + " - 1 = " + format_number(k));
  g.set_pq(*d.p, *d.q);
}

const FieldSpec& Theorem5Gains::k_domain() { return degree_fields()[0]; }

void Theorem5Gains::check_k(double k, const std::string& key) {
  if (!k_domain().contains(k)) throw InputError({"", 0, key}, k_domain().expected_number(), format_number(k));
}

void Theorem5Gains::validate() const {
  check_k(k_, has_pq() ? "controller.p" : "controller.k");
  for (int i = 1; i <= 2; ++i) {
    const SubsystemGains& s = subsystem(i);
    const std::size_t n = i == 1 ? 2 : 3;
    require_length(s.l, n, sub_key(i, "l"));
    if (s.beta) require_length(*s.beta, n, sub_key(i, "beta"));
    // Any finite gains run (a design outside the study file's domains diverges and is reported
    // so); only the file is held to the domains of subsystem_fields(), except beta, whose
    // powers sig(x)^beta need beta > 0.
    for (const Field<SubsystemGains>& f : subsystem_fields())
      for (double x : f.get(s).x)
        if (!std::isfinite(x))
          throw InputError({"", 0, sub_key(i, f.key)}, "finite numbers", format_number(x));
    check_field(*find_field(subsystem_fields(), "beta"), find_field(subsystem_fields(), "beta")->get(s),
                "controller.sub" + std::to_string(i));
  }
}

std::optional<GainEntry> gain_entry(std::string_view field) {
  for (const Field<SubsystemGains>& f : subsystem_fields())
    if (f.kind == FieldSpec::Kind::kNumbers)
      if (const auto j = indexed(field, f.key, first_index(f.key))) return GainEntry{f.key, *j};
  return std::nullopt;
}

std::vector<GainParameter> gain_parameters(const Theorem5Gains& g) {
  std::vector<GainParameter> out;
  out.push_back({"k", g.k(), &Theorem5Gains::k_domain(), false});
  for (int i = 1; i <= 2; ++i) {
    const std::string sub = "sub" + std::to_string(i) + ".";
    for (const Field<SubsystemGains>& f : subsystem_fields()) {
      const std::vector<double> x = f.get(g.subsystem(i)).x;
      const bool array = f.kind == FieldSpec::Kind::kNumbers;
      for (std::size_t j = 0; j < x.size(); ++j)
        out.push_back({sub + std::string(f.key) + (array ? std::to_string(j + static_cast<std::size_t>(first_index(f.key))) : ""),
                       x[j], &f, f.lo >= 0.0});  // a positive gain: log scale
    }
  }
  return out;
}

double get_gain(const Theorem5Gains& g, std::string_view name) {
  if (name == "k") return g.k();
  const auto at = place(g, name);
  if (!at)
    throw InputError({"", 0, std::string(name)}, "a gain name (k, sub1.l1, sub2.a_b, ...)",
                     "unknown gain '" + std::string(name) + "'");
  return at->field->get(g.subsystem(at->sub)).x[at->entry];
}

void set_gain(Theorem5Gains& g, std::string_view name, double value) {
  const std::string key(name);
  if (name == "k") {
    Theorem5Gains::check_k(value, key);
    g.set_k(value);
    return;
  }
  const auto at = place(g, name);
  if (!at)
    throw InputError({"", 0, key}, "a gain name (k, sub1.l1, sub2.a_b, ...)",
                     "unknown gain '" + key + "'");
  if (!at->field->contains(value)) throw InputError({"", 0, key}, at->field->expected_number(), format_number(value));
  SubsystemGains& s = g.subsystem(at->sub);
  FieldValue v = at->field->get(s);
  v.x[at->entry] = value;
  at->field->set(s, v);
}

}  // namespace chaintune::control
