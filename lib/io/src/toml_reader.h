#pragma once
// Strict reading of a TOML table: every key read is marked, every key not read is an error,
// and every error names the file, the line, the key path and what was expected.

#include <array>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "chaintune/core/error.h"
#include "chaintune/core/fields.h"

namespace chaintune::io {

class TableReader {
 public:
  // `table` may be null (an absent section): then every read gives its default.
  TableReader(const toml::table* table, std::string key_path, std::string file);

  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] double number(std::string_view key, double fallback, const FieldSpec& domain);
  [[nodiscard]] std::optional<double> optional_number(std::string_view key, const FieldSpec& domain);
  // An integer of `domain` (kInteger: its [lo, hi], an infinite end none, and its `accepts`).
  [[nodiscard]] long integer(std::string_view key, long fallback, const FieldSpec& domain);
  [[nodiscard]] std::optional<long> optional_integer(std::string_view key, const FieldSpec& domain);
  [[nodiscard]] std::string string(std::string_view key, std::string fallback);
  [[nodiscard]] bool boolean(std::string_view key, bool fallback);
  // One of `names`; a bad value lists the valid ones.
  [[nodiscard]] std::string choice(std::string_view key, std::string fallback,
                                   const std::vector<std::string>& names);
  // A number array; `size` < 0 means any length >= 1.
  [[nodiscard]] std::optional<std::vector<double>> optional_numbers(std::string_view key, int size,
                                                                    const FieldSpec& domain);
  [[nodiscard]] std::vector<double> numbers(std::string_view key, std::vector<double> fallback,
                                            int size, const FieldSpec& domain);
  template <std::size_t N>
  [[nodiscard]] std::array<double, N> pair_or_array(std::string_view key, std::array<double, N> fb,
                                                    const FieldSpec& domain) {
    auto v = numbers(key, std::vector<double>(fb.begin(), fb.end()), static_cast<int>(N), domain);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
    return out;
  }
  // As pair_or_array, but a single number is accepted too and applies to every entry.
  template <std::size_t N>
  [[nodiscard]] std::array<double, N> array_or_scalar(std::string_view key, std::array<double, N> fb,
                                                      const FieldSpec& domain) {
    if (is_number(key)) {
      const double x = number(key, 0.0, domain);
      std::array<double, N> out;
      out.fill(x);
      return out;
    }
    return pair_or_array(key, fb, domain);
  }
  [[nodiscard]] bool is_number(std::string_view key) const;
  [[nodiscard]] bool is_table(std::string_view key) const;

  // A sub-table (null reader if absent). A non-table value there is an error.
  [[nodiscard]] TableReader table(std::string_view key);
  // An array of strings (fallback if absent); `allow_empty` false makes [] an error.
  [[nodiscard]] std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback,
                                                 bool allow_empty);
  // An array of tables ([[key]] in TOML), one reader each, path "key[i]" (none if absent).
  [[nodiscard]] std::vector<TableReader> tables(std::string_view key);
  // The raw node of a key, marked as read (null if absent): for values of more than one type.
  [[nodiscard]] const toml::node* node(std::string_view key) { return get(key); }

  // The keys of this table, in file order (none for an absent table); reading them is up to
  // the caller (number(), table(), ...).
  [[nodiscard]] std::vector<std::string> keys() const;

  // Throws InputError for the first key that was never read.
  void finish() const;

  // Location of a key (or of this table when the key is absent), for cross-field errors.
  [[nodiscard]] SourceLocation where(std::string_view key) const;
  [[nodiscard]] const std::string& key_path() const { return path_; }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  [[nodiscard]] std::string child_path(std::string_view key) const;
  [[nodiscard]] SourceLocation where_node(const toml::node& n, std::string_view key) const;
  const toml::node* get(std::string_view key);

  const toml::table* table_;
  std::string path_, file_;
  std::set<std::string, std::less<>> used_;
};

// The text of an input file; `what` names it in messages ("study file"), `key` is the command
// line's name for it (STUDY). A folder, a missing or an unreadable file is an InputError.
[[nodiscard]] std::string read_input_file(const std::string& path, const std::string& what, const std::string& key);
// Parses TOML; a syntax error is an InputError "NAME:LINE: invalid TOML: ...".
[[nodiscard]] toml::table parse_toml(std::string_view text, const std::string& name);

// A float as TOML writes it (1.0, not 1), for messages that must tell it from an integer.
[[nodiscard]] std::string describe_float(double x);

// Describes a node for "got ..." in messages: a value, or its type.
[[nodiscard]] std::string describe_node(const toml::node& n);

}  // namespace chaintune::io
