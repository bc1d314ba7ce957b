#include "chaintune/core/fields.h"

#include <algorithm>
#include <stdexcept>

#include "chaintune/core/error.h"

namespace chaintune {

namespace {

using Kind = FieldSpec::Kind;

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

std::string integer_text(double x) {
  if (std::fabs(x) >= 1e6 && std::fmod(x, 1e6) == 0.0) return plain(x);  // 1e8, not 100000000
  return std::to_string(static_cast<long>(x));
}

}  // namespace

bool FieldSpec::contains(double x) const {
  if (kind == Kind::kChoice || kind == Kind::kChoices) return x >= 0 && x < static_cast<double>(choices.size()) && x == std::floor(x);
  if (kind == Kind::kBoolean) return x == 0.0 || x == 1.0;
  if (std::isnan(x) || (std::isinf(x) && !(allow_infinite && x > 0))) return false;
  if (kind == Kind::kInteger && x != std::floor(x)) return false;
  return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

bool FieldSpec::contains(const FieldValue& v) const {
  if (kind == Kind::kNumberOrText) return v.x.empty() && v.s.empty() ? optional : accepts == nullptr || accepts(v);
  if (kind == Kind::kText || kind == Kind::kTexts) return !required || !v.s.empty();
  if (kind == Kind::kLiterals) {  // all numbers or none
    const auto numbers = std::count_if(v.x.begin(), v.x.end(), [](double x) { return !std::isnan(x); });
    return (!required || !v.s.empty()) && (numbers == 0 || numbers == static_cast<long>(v.s.size()));
  }
  if (kind == Kind::kInteger && v.is_unsigned)  // never below 0; above a finite hi only if it says so
    return (!(lo > 0) || v.u() >= static_cast<std::uint64_t>(lo)) &&
           (!std::isfinite(hi) || v.u() <= static_cast<std::uint64_t>(hi));
  if (kind == Kind::kInteger && optional && v.x.empty()) return true;  // an optional integer, absent
  if (kind == Kind::kInteger) return contains(static_cast<double>(v.n)) && (accepts == nullptr || accepts(v));
  if (v.x.empty()) return optional;
  if (kind != Kind::kNumbers && kind != Kind::kChoices && v.x.size() != 1) return false;
  if (kind == Kind::kNumbers && size > 0 && static_cast<int>(v.x.size()) != size) return false;
  for (double x : v.x)
    if (!contains(x)) return false;
  return true;
}

std::string FieldSpec::domain() const {
  if (kind == Kind::kNumberOrText || !expected.empty()) return std::string(expected);
  if (kind == Kind::kText) return "a string";
  if (kind == Kind::kTexts) return "an array of strings";
  if (kind == Kind::kLiterals)
    return std::string(required ? "a non-empty array" : "an array") +
           " of values of one kind: numbers, or strings and booleans (each as `--set key=value` takes it)";
  if (kind == Kind::kChoice || kind == Kind::kChoices) {
    std::string s = kind == Kind::kChoices ? "names among " : "";
    for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : "\"") + std::string(choices[i]) + "\"";
    return s;
  }
  if (kind == Kind::kBoolean) return "true, false";
  std::string range;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (kind == Kind::kInteger) {
    range = "integer";
    if (has_lo && has_hi) range.append(" ").append(integer_text(lo)).append("..").append(integer_text(hi));
    else if (has_lo) range.append(" >= ").append(integer_text(lo));
  } else if (has_lo && has_hi) {
    range = std::string(lo_open ? "(" : "[") + plain(lo) + ", " + plain(hi) + (hi_open ? ")" : "]");
  } else if (has_lo) {
    range = std::string(lo_open ? "> " : ">= ") + plain(lo);
  } else if (has_hi) {
    range = std::string(hi_open ? "< " : "<= ") + plain(hi);
  }
  if (allow_infinite) range += range.empty() ? "any, `inf` allowed" : ", `inf` allowed";
  if (kind != Kind::kNumbers) return range.empty() ? "finite" : range;
  std::string count = size > 0 ? std::to_string(size) + " numbers"
                      : size_like.empty() ? "numbers"
                      : size_like == key  ? "n numbers (as many as the default has)"
                                          : "as many numbers as `" + std::string(size_like) + "`";
  if (size == 2 && size_like.empty()) count = "two numbers";
  if (size == 5 && size_like.empty()) count = "five numbers";
  std::string s = count + (range.empty() ? "" : ", each " + range);
  if (scalar_fills) s += "; one number applies to all";
  return s;
}

std::string FieldSpec::expected_number() const {
  const std::string what = allow_infinite ? "a number" : "a finite number";
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return what;
  if (!has_hi) return what + (lo_open ? " > " : " >= ") + format_number(lo);
  if (!has_lo) return what + (hi_open ? " < " : " <= ") + format_number(hi);
  return what + " in " + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
}

std::string FieldSpec::expected_integer() const {
  if (!expected.empty()) return std::string(expected);
  const auto whole = [](double x) { return std::to_string(static_cast<long long>(x)); };
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) return "an integer in [" + whole(lo) + ", " + whole(hi) + "]";
  if (has_lo) return "an integer >= " + whole(lo);
  if (has_hi) return "an integer <= " + whole(hi);
  return "an integer";
}

std::string FieldSpec::expected_numbers(int count) const {
  const std::string one = expected_number();  // "a finite number > 0" -> "finite numbers > 0"
  const std::size_t at = one.find("number") + 6;
  std::string out = "an array";
  if (count >= 0) out.append(" of ").append(std::to_string(count));
  return out.append(" of ").append(one, 2, at - 2).append("s").append(one, at, std::string::npos);
}

std::string FieldSpec::text(const FieldValue& v) const {
  const auto quoted = [](const std::string& t) { return std::string("\"").append(t).append("\""); };
  switch (kind) {
    case Kind::kText: return v.s.empty() ? "\"\"" : quoted(v.s[0]);
    case Kind::kTexts: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.s.size(); ++i) out.append(i ? ", " : "").append(quoted(v.s[i]));
      return out + "]";
    }
    case Kind::kLiterals: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.s.size(); ++i) out.append(i ? ", " : "").append(v.s[i]);
      return out + "]";
    }
    case Kind::kInteger:
      if (optional && v.x.empty()) return "none";
      return v.is_unsigned ? std::to_string(v.u()) : std::to_string(v.n);
    case Kind::kChoice: return std::string("\"").append(choices[static_cast<std::size_t>(v.x.at(0))]).append("\"");
    case Kind::kChoices: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.x.size(); ++i) {
        const double x = v.x[i];
        const bool named = x >= 0 && x < static_cast<double>(choices.size());
        out.append(i ? ", " : "").append(named ? quoted(std::string(choices[static_cast<std::size_t>(x)])) : format_number(x));
      }
      return out + "]";
    }
    case Kind::kBoolean: return v.x.at(0) != 0.0 ? "true" : "false";
    case Kind::kNumber: return v.x.empty() ? "none" : plain(v.x[0]);
    case Kind::kNumberOrText: return !v.x.empty() ? plain(v.x[0]) : v.s.empty() ? "none" : quoted(v.s[0]);
    case Kind::kNumbers: {
      std::string s = "[";
      for (std::size_t i = 0; i < v.x.size(); ++i) s += (i ? ", " : "") + plain(v.x[i]);
      return s + "]";
    }
  }
  return "";
}

std::string fields_markdown(std::span<const FieldSpec* const> specs,
                            const std::vector<std::vector<FieldValue>>& defaults) {
  std::string md = "| key | unit | default | domain | meaning |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const FieldSpec& f = *specs[i];
    std::string def;
    if (!f.default_doc.empty()) {
      def = std::string(f.default_doc);
    } else if (f.required) {
      def = "required";
    } else {
      for (std::size_t j = 0; j < defaults[i].size(); ++j) def += (j ? " / `" : "`") + f.text(defaults[i][j]) + "`";
    }
    std::string domain = f.domain();
    if (!f.note.empty()) domain += "; " + std::string(f.note);
    md += "| `" + std::string(f.key) + "` | " + (f.unit.empty() ? "" : std::string(f.unit) + " ") + "| " + def +
          " | " + domain + " | " + std::string(f.meaning) + " |\n";
  }
  return md;
}

void check_field(const FieldSpec& f, const FieldValue& v, std::string_view section) {
  if (f.contains(v)) return;
  std::string got = f.kind == Kind::kInteger || f.kind == Kind::kText || f.kind == Kind::kTexts ||
                            f.kind == Kind::kNumberOrText || f.kind == Kind::kChoices || f.kind == Kind::kLiterals
                        ? f.text(v)
                        : "none";
  if (f.kind != Kind::kInteger && f.kind != Kind::kNumberOrText && f.kind != Kind::kChoices &&
      f.kind != Kind::kLiterals && !v.x.empty()) {
    got.clear();
    if (f.kind == Kind::kNumbers) got.push_back('[');
    for (std::size_t i = 0; i < v.x.size(); ++i) got.append(i ? ", " : "").append(format_number(v.x[i]));
    if (f.kind == Kind::kNumbers) got += "]";
  }
  const std::string expected = f.kind == Kind::kNumber    ? f.expected_number()
                               : f.kind == Kind::kNumbers ? f.expected_numbers(f.size)
                               : f.kind == Kind::kInteger ? f.expected_integer()
                                                          : f.domain();
  throw InputError({"<study>", 0, std::string(section) + "." + std::string(f.key)}, expected, got);
}

namespace fields_detail {
void field_mismatch(std::string_view key, const char* what) {
  throw std::logic_error(std::string("field list: \"").append(key).append("\" is stated as ").append(what));
}
}  // namespace fields_detail

}  // namespace chaintune
