#include "fields_io.h"

#include <charconv>
#include <cmath>
#include <cstdint>

#include "chaintune/core/error.h"

#include <algorithm>

namespace chaintune::io {

namespace {
using Kind = FieldSpec::Kind;

// A number as a TOML value that reads back to the same double (a float stays a float).
std::string toml_float(double x) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, x);
  std::string s(b, r.ptr);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";  // "1" would be an integer
  return s;
}

// An entry of a kLiterals array as the text `--set key=` takes.
Literal literal(const toml::node& n, const TableReader& r, const std::string& key) {
  if (auto i = n.as_integer()) return {std::to_string(i->get()), static_cast<double>(i->get())};
  if (auto f = n.as_floating_point()) {
    if (std::isnan(f->get())) throw InputError(r.where(key), "numbers (not nan), strings or booleans", "nan");
    return {toml_float(f->get()), f->get()};
  }
  if (auto s = n.as_string()) {
    for (char c : s->get())
      if (c == '"' || c == '\\' || static_cast<unsigned char>(c) < 0x20)
        throw InputError(r.where(key), "strings without quotes, backslashes or control characters", describe_node(n));
    return {"\"" + s->get() + "\"", std::nullopt};
  }
  if (auto b = n.as_boolean()) return {b->get() ? "true" : "false", std::nullopt};
  throw InputError(r.where(key), "numbers, strings or booleans", describe_node(n));
}

}  // namespace

FieldValue read_value(TableReader& r, const FieldSpec& f, const FieldValue& fallback, int size) {
  const std::string key(f.key);
  if (f.required && !r.has(key))
    throw InputError(r.where(key),
                     !f.note.empty()                ? std::string(f.note)
                     : f.kind == Kind::kNumbers     ? "an array of numbers"
                     : f.kind == Kind::kLiterals    ? f.domain()
                                                    : "a value",
                     "none");
  if (f.optional && !r.has(key)) return {};
  switch (f.kind) {
    case Kind::kNumber:
      return {{r.number(key, f.optional ? 0.0 : fallback.x.at(0), f)}};
    case Kind::kInteger: {
      const long n = r.integer(key, fallback.n, f);
      if (f.optional) return {{static_cast<double>(n)}, n};  // present (absent returned above)
      return {{}, n};
    }
    case Kind::kBoolean:
      return {{r.boolean(key, fallback.x.at(0) != 0.0) ? 1.0 : 0.0}};
    case Kind::kChoice: {
      const std::vector<std::string> names(f.choices.begin(), f.choices.end());
      const std::string name = r.choice(key, names.at(static_cast<std::size_t>(fallback.x.at(0))), names);
      return {{static_cast<double>(std::find(names.begin(), names.end(), name) - names.begin())}};
    }
    case Kind::kText: {
      FieldValue v;
      const std::string text = r.string(key, fallback.s.empty() ? std::string() : fallback.s[0]);
      if (!text.empty()) v.s = {text};
      if (f.required && text.empty()) throw InputError(r.where(key), std::string(f.note.empty() ? "a string" : f.note), "\"\"");
      return v;
    }
    case Kind::kTexts: {
      FieldValue v;
      v.s = r.strings(key, fallback.s, true);
      return v;
    }
    case Kind::kChoices: {
      if (!r.has(key)) return fallback;
      FieldValue v;
      for (const std::string& name : r.strings(key, {}, f.optional)) {
        const auto at = std::find(f.choices.begin(), f.choices.end(), name);
        if (at == f.choices.end()) throw InputError(r.where(key), f.domain(), "\"" + escape_control(name) + "\"");
        v.x.push_back(static_cast<double>(at - f.choices.begin()));
      }
      return v;
    }
    case Kind::kNumberOrText: {
      if (!r.has(key)) return fallback;
      FieldValue v;
      if (r.is_number(key)) {
        try {
          v.x = {r.number(key, 0.0, FieldSpec{.allow_infinite = true})};
        } catch (const InputError&) {  // NaN or -inf, which no codec field takes
          throw InputError(r.where(key), std::string(f.expected), "a number that is not finite");
        }
      } else {
        v.s = {r.string(key, "")};
      }
      if (!f.contains(v)) throw InputError(r.where(key), std::string(f.expected), f.text(v));
      return v;
    }
    case Kind::kLiterals: {
      if (!r.has(key)) return fallback;
      const toml::node& n = *r.node(key);
      const toml::array* a = n.as_array();
      if (a == nullptr || (a->empty() && f.required)) throw InputError(r.where(key), f.domain(), describe_node(n));
      std::vector<Literal> entries;
      for (const toml::node& e : *a) entries.push_back(literal(e, r, key));
      const FieldValue v = fields_detail::to_value(entries);
      if (!f.contains(v)) throw InputError(r.where(key), f.domain(), "a mixed array " + f.text(v));
      return v;
    }
    case Kind::kNumbers:
      if (f.scalar_fills && r.is_number(key))
        return {std::vector<double>(static_cast<std::size_t>(std::max(size, 1)), r.number(key, 0.0, f))};
      return {r.numbers(key, fallback.x, size, f)};
  }
  return fallback;
}

void write_value(toml::table& t, const FieldSpec& f, const FieldValue& v) {
  switch (f.kind) {
    case Kind::kNumber:
      if (!v.x.empty()) t.insert(f.key, v.x[0]);
      break;
    case Kind::kInteger:
      if (f.optional && v.x.empty()) break;
      // A TOML integer is an int64: an unsigned value above it (a seed built in code) cannot be
      // written, and is refused rather than written as a negative number.
      if (v.is_unsigned && v.u() > static_cast<std::uint64_t>(INT64_MAX))
        throw InputError({"", 0, std::string(f.key)}, "an integer below 2^63 (what a study file holds)",
                         std::to_string(v.u()));
      t.insert(f.key, static_cast<std::int64_t>(v.n));
      break;
    case Kind::kBoolean: t.insert(f.key, v.x.at(0) != 0.0); break;
    case Kind::kChoice: t.insert(f.key, std::string(f.choices[static_cast<std::size_t>(v.x.at(0))])); break;
    case Kind::kText:
      if (!v.s.empty()) t.insert(f.key, v.s[0]);
      break;
    case Kind::kChoices: {
      toml::array a;
      for (double x : v.x) a.push_back(std::string(f.choices[static_cast<std::size_t>(x)]));
      t.insert(f.key, std::move(a));
      break;
    }
    case Kind::kNumberOrText:
      if (!v.x.empty()) t.insert(f.key, v.x[0]);
      else if (!v.s.empty()) t.insert(f.key, v.s[0]);
      break;
    case Kind::kTexts: {
      toml::array a;
      for (const std::string& x : v.s) a.push_back(x);
      t.insert(f.key, std::move(a));
      break;
    }
    case Kind::kLiterals: {  // each text is a TOML value: parse it back
      toml::array a;
      for (const std::string& text : v.s) a.push_back(*toml::parse("v = " + text)["v"].node());
      t.insert(f.key, std::move(a));
      break;
    }
    case Kind::kNumbers: {
      if (v.x.empty() && f.optional) break;
      toml::array a;
      for (double x : v.x) a.push_back(x);
      t.insert(f.key, std::move(a));
      break;
    }
  }
}

}  // namespace chaintune::io
