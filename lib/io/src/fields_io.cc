#include "fields_io.h"

#include <cstdint>

#include "chaintune/core/error.h"

#include <algorithm>
#include <climits>

namespace chaintune::io {

namespace {
using Kind = FieldSpec::Kind;

long long_of(double x, long infinite) { return std::isfinite(x) ? static_cast<long>(x) : infinite; }
}  // namespace

FieldValue read_value(TableReader& r, const FieldSpec& f, const FieldValue& fallback, int size) {
  const std::string key(f.key);
  if (f.required && !r.has(key))
    throw InputError(r.where(key),
                     !f.note.empty() ? std::string(f.note) : f.kind == Kind::kNumbers ? "an array of numbers" : "a value",
                     "none");
  if (f.optional && !r.has(key)) return {};
  switch (f.kind) {
    case Kind::kNumber:
      return {{r.number(key, f.optional ? 0.0 : fallback.x.at(0), f)}};
    case Kind::kInteger:
      return {{}, r.integer(key, fallback.n, long_of(f.lo, LONG_MIN), long_of(f.hi, LONG_MAX))};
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
