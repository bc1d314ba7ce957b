#pragma once
// Options fields, each defined once. A section of a study file ([simulation], [tune], a target
// type, ...) is a list of Field<O>: each key's name, unit, kind, domain, default (a
// default-constructed O, or the fallback the reader is given) and meaning, and how it reads and
// writes O. The study loader, the resolved-study writer, the options' validate() and the
// reference tables of docs/study-file.md (generated, checked by a test) all follow the lists.
// Conditions between keys (a whole number of periods, |initial| <= bound) stay where they are
// checked; `note` states them in the docs.

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace chaintune {

// A field's value: its numbers (a number, the entries of an array, a choice's index, a
// boolean's 0 or 1; none for an optional field that is absent), or an integer (an unsigned one,
// a seed, kept as its bit pattern: seeds built in code may exceed what a file can hold; an
// optional integer, std::optional<long>, also holds it in x, and none there when absent).
struct FieldValue {
  std::vector<double> x;
  long n = 0;
  bool is_unsigned = false;
  std::vector<std::string> s;  // a text field's text (none: absent), a list's entries
  [[nodiscard]] std::uint64_t u() const { return static_cast<std::uint64_t>(n); }
};

// A value as a TOML file writes it, kept as that text (what `--set key=` takes): a number, a
// string (in its quotes) or a boolean; `number` when it is a number.
struct Literal {
  std::string text;
  std::optional<double> number;
  bool operator==(const Literal&) const = default;
};

struct FieldSpec {
  // kLiterals: an array of Literal (a sweep axis' values), all numbers or none.
  // kNumberOrText: a field with a codec of its own (codec_field): a number, or a text its set()
  // parses ("10%"); `accepts` decides the domain and `expected` states it.
  // kChoices: a list of names (a std::vector of an enum), each one of `choices`.
  enum class Kind { kNumber, kInteger, kChoice, kBoolean, kNumbers, kText, kTexts, kNumberOrText, kChoices, kLiterals };
  std::string_view key;
  std::string_view unit = "";
  Kind kind = Kind::kNumber;
  double lo = -INFINITY, hi = INFINITY;  // kNumber(s), kInteger: the domain (an infinite end: none)
  bool lo_open = false, hi_open = false;
  bool allow_infinite = false;  // kNumber(s): inf is a value (no limit)
  int size = 1;                 // kNumbers: the entries; -1: any number >= 1
  std::string_view size_like = "";  // kNumbers: as many entries as this key of the section has
  double fill = NAN;            // kNumbers with size_like: absent = that many entries of this
  bool scalar_fills = false;    // kNumbers: one number applies to every entry
  bool optional = false;        // may be absent: no value, and written as no key
  bool required = false;        // must be given
  std::span<const std::string_view> choices = {};  // kChoice, kChoices: the names, in the enum's order
  std::string_view note = "";         // what the domain column adds (conditions between keys)
  std::string_view meaning = "";      // the docs' description (Markdown)
  std::string_view default_doc = "";  // the docs' default, where it is not the struct's own
  // kNumberOrText, kInteger: a given value in the domain (kInteger: besides [lo, hi], an odd p)
  bool (*accepts)(const FieldValue&) = nullptr;
  std::string_view expected = "";  // with `accepts`: the domain, as errors and docs state it

  // One number (an entry of kNumbers) inside the domain.
  [[nodiscard]] bool contains(double x) const;
  [[nodiscard]] bool contains(const FieldValue& v) const;
  // The domain as the docs' tables state it: "> 0", "integer 1..10000", "\"a\", \"b\"".
  [[nodiscard]] std::string domain() const;
  // A number of the domain as an error says what was expected, the same from the loader and
  // from validate(): "a finite number > 0", "a number >= 0" (inf allowed), "a finite number in
  // (-1, 0]"; and `size` of them (-1: any count >= 1), "an array of 2 of finite numbers > 0".
  [[nodiscard]] std::string expected_number() const;
  [[nodiscard]] std::string expected_numbers(int size) const;
  // An integer of the domain, likewise: "an integer in [1, 10000]", "an integer >= 0".
  [[nodiscard]] std::string expected_integer() const;
  // A value as a study file writes it: 1e-9, [1, 1], "rk4", true.
  [[nodiscard]] std::string text(const FieldValue& v) const;
};

template <typename O>
struct Field : FieldSpec {
  FieldValue (*get)(const O&) = nullptr;
  void (*set)(O&, const FieldValue&) = nullptr;
};

// ---- building a list: field<&O::member>({...spec...}) -----------------------------------------

namespace fields_detail {
template <typename M>
struct member;
template <typename C, typename T>
struct member<T C::*> {
  using owner = C;
  using type = T;
};

template <typename T>
struct is_enum_vector : std::false_type {};
template <typename E>
struct is_enum_vector<std::vector<E>> : std::bool_constant<std::is_enum_v<E>> {};

template <typename T>
FieldValue to_value(const T& v) {
  if constexpr (std::is_same_v<T, std::vector<Literal>>) {  // texts in s, numbers (or NaN) in x
    FieldValue f;
    for (const Literal& l : v) {
      f.s.push_back(l.text);
      f.x.push_back(l.number.value_or(NAN));
    }
    return f;
  } else if constexpr (std::is_same_v<T, bool>) {
    return {{v ? 1.0 : 0.0}};
  } else if constexpr (std::is_enum_v<T>) {
    return {{static_cast<double>(static_cast<int>(v))}};
  } else if constexpr (std::is_floating_point_v<T>) {
    return {{v}};
  } else if constexpr (std::is_integral_v<T>) {
    return {{}, static_cast<long>(v), std::is_unsigned_v<T>};
  } else if constexpr (std::is_same_v<T, std::string>) {
    FieldValue f;
    if (!v.empty()) f.s = {v};
    return f;
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    FieldValue f;
    f.s = v;
    return f;
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    return v ? FieldValue{{*v}} : FieldValue{};
  } else if constexpr (std::is_same_v<T, std::optional<long>>) {
    return v ? FieldValue{{static_cast<double>(*v)}, *v} : FieldValue{};
  } else if constexpr (is_enum_vector<T>::value) {
    FieldValue f;
    for (const auto e : v) f.x.push_back(static_cast<double>(static_cast<int>(e)));
    return f;
  } else if constexpr (std::is_same_v<T, std::optional<std::vector<double>>>) {
    return v ? FieldValue{*v} : FieldValue{};
  } else {  // std::array<double, N>, std::vector<double>
    return {std::vector<double>(v.begin(), v.end())};
  }
}

template <typename T>
void from_value(T& out, const FieldValue& v) {
  if constexpr (std::is_same_v<T, std::vector<Literal>>) {
    out.clear();
    for (std::size_t i = 0; i < v.s.size(); ++i)
      out.push_back({v.s[i], i < v.x.size() && !std::isnan(v.x[i]) ? std::optional<double>(v.x[i]) : std::nullopt});
  } else if constexpr (std::is_same_v<T, bool>) {
    out = v.x.at(0) != 0.0;
  } else if constexpr (std::is_enum_v<T>) {
    out = static_cast<T>(static_cast<int>(v.x.at(0)));
  } else if constexpr (std::is_floating_point_v<T>) {
    out = v.x.at(0);
  } else if constexpr (std::is_integral_v<T>) {
    out = static_cast<T>(v.n);
  } else if constexpr (std::is_same_v<T, std::string>) {
    out = v.s.empty() ? std::string() : v.s[0];
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    out = v.s;
  } else if constexpr (std::is_same_v<T, std::optional<double>>) {
    out = v.x.empty() ? std::nullopt : std::optional<double>(v.x[0]);
  } else if constexpr (std::is_same_v<T, std::optional<long>>) {
    out = v.x.empty() ? std::nullopt : std::optional<long>(v.n);
  } else if constexpr (std::is_same_v<T, std::optional<std::vector<double>>>) {
    out = v.x.empty() ? std::nullopt : std::optional<std::vector<double>>(v.x);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    out = v.x;
  } else if constexpr (is_enum_vector<T>::value) {
    out.clear();
    for (double x : v.x) out.push_back(static_cast<typename T::value_type>(static_cast<int>(x)));
  } else {  // std::array<double, N>
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = v.x.at(i);
  }
}
}  // namespace fields_detail

namespace fields_detail {
template <typename T>
struct traits {
  static constexpr bool supported = std::is_same_v<T, bool> || std::is_enum_v<T> || std::is_arithmetic_v<T>;
  static constexpr bool optional = false;
  static constexpr int size = 1;  // entries of a kNumbers field: fixed, or -1 for any
  static constexpr FieldSpec::Kind kind = std::is_same_v<T, bool>       ? FieldSpec::Kind::kBoolean
                                          : std::is_enum_v<T>           ? FieldSpec::Kind::kChoice
                                          : std::is_floating_point_v<T> ? FieldSpec::Kind::kNumber
                                                                        : FieldSpec::Kind::kInteger;
};
template <std::size_t N>
struct traits<std::array<double, N>> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = static_cast<int>(N);
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kNumbers;
};
template <>
struct traits<std::vector<double>> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = -1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kNumbers;
};
template <>
struct traits<std::string> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = 1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kText;
};
template <typename E>
  requires std::is_enum_v<E>
struct traits<std::vector<E>> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = -1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kChoices;
};
template <>
struct traits<std::vector<Literal>> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = -1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kLiterals;
};
template <>
struct traits<std::vector<std::string>> {
  static constexpr bool supported = true, optional = false;
  static constexpr int size = -1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kTexts;
};
template <>
struct traits<std::optional<double>> {
  static constexpr bool supported = true, optional = true;
  static constexpr int size = 1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kNumber;
};
template <>
struct traits<std::optional<long>> {
  static constexpr bool supported = true, optional = true;
  static constexpr int size = 1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kInteger;
};
template <>
struct traits<std::optional<std::vector<double>>> {
  static constexpr bool supported = true, optional = true;
  static constexpr int size = -1;
  static constexpr FieldSpec::Kind kind = FieldSpec::Kind::kNumbers;
};
// A list that states what its member's type already says, differently, is a programming error.
[[noreturn]] void field_mismatch(std::string_view key, const char* what);
}  // namespace fields_detail

// The field of member M: its kind, its entries (std::array<double, N>: N; a vector: any, or as
// many as size_like) and whether it may be absent (std::optional) come from M's type; `spec`
// gives the rest (choices for an enum: its names, in the enum's order).
template <auto M>
Field<typename fields_detail::member<decltype(M)>::owner> field(FieldSpec spec) {
  using O = typename fields_detail::member<decltype(M)>::owner;
  using T = typename fields_detail::member<decltype(M)>::type;
  using Traits = fields_detail::traits<T>;
  static_assert(Traits::supported, "a field's member is bool, an enum, a std::vector of an enum, a number, std::array<double, N>, "
                                   "std::vector<double>, std::string, std::vector<std::string>, std::vector<Literal> "
                                   "or std::optional of a double, a long or a std::vector<double>");
  // Absent is a std::optional without a value, or an empty vector or text.
  constexpr bool kAbsentIsEmpty = std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::string> ||
                                  std::is_same_v<T, std::vector<std::string>> || std::is_same_v<T, std::vector<Literal>>;
  if (spec.optional && !Traits::optional && !kAbsentIsEmpty)
    fields_detail::field_mismatch(spec.key, "optional, but neither a std::optional nor a std::vector");
  if (spec.size != 1 && Traits::size > 0 && spec.size != Traits::size)
    fields_detail::field_mismatch(spec.key, "an entry count other than its std::array's");
  if ((Traits::kind == FieldSpec::Kind::kChoice || Traits::kind == FieldSpec::Kind::kChoices) != !spec.choices.empty())
    fields_detail::field_mismatch(spec.key, "choices without an enum, or an enum without choices");
  spec.kind = Traits::kind;
  spec.optional = spec.optional || Traits::optional;
  if (Traits::kind == FieldSpec::Kind::kNumbers && (spec.size == 1 || Traits::size > 0)) spec.size = Traits::size;
  Field<O> f;
  static_cast<FieldSpec&>(f) = spec;
  f.get = [](const O& o) { return fields_detail::to_value(o.*M); };
  f.set = [](O& o, const FieldValue& v) { fields_detail::from_value(o.*M, v); };
  return f;
}

// A field whose value is read and written by its own functions (kind kNumberOrText): `get`
// gives the number, or the text, or nothing when absent; `set` takes a value `accepts` passed.
template <typename O>
Field<O> codec_field(FieldSpec spec, FieldValue (*get)(const O&), void (*set)(O&, const FieldValue&)) {
  spec.kind = FieldSpec::Kind::kNumberOrText;
  spec.optional = true;
  Field<O> f;
  static_cast<FieldSpec&>(f) = spec;
  f.get = get;
  f.set = set;
  return f;
}

// ---- using a list ---------------------------------------------------------------------------

// The docs' table of a section, `defaults` giving the default column (two for a section whose
// default differs between its tables, "sub1 / sub2").
std::string fields_markdown(std::span<const FieldSpec* const> specs,
                            const std::vector<std::vector<FieldValue>>& defaults);

template <typename O>
std::string fields_markdown(std::span<const Field<O>> list, std::initializer_list<O> defaults = {O{}}) {
  std::vector<const FieldSpec*> specs;
  std::vector<std::vector<FieldValue>> values(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    specs.push_back(&list[i]);
    for (const O& d : defaults) values[i].push_back(list[i].get(d));
  }
  return fields_markdown(specs, values);
}

// Throws InputError naming `section.key` and its domain for the first value of `o` outside it.
void check_field(const FieldSpec& f, const FieldValue& v, std::string_view section);
template <typename O>
void check_fields(std::span<const Field<O>> list, const O& o, std::string_view section) {
  for (const Field<O>& f : list) check_field(f, f.get(o), section);
}

// The field named `key` of a list (null: none).
template <typename O>
const Field<O>* find_field(std::span<const Field<O>> list, std::string_view key) {
  for (const Field<O>& f : list)
    if (f.key == key) return &f;
  return nullptr;
}

}  // namespace chaintune
