#include "toml_reader.h"

#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace chaintune::io {

std::string read_input_file(const std::string& path, const std::string& what, const std::string& key) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError({path, 0, key}, "a " + what + " (TOML)", "a folder");
  std::ifstream in(path);
  if (!in) throw InputError::at({path, 0, key}, path + ": cannot read the " + what + " (no such file or not readable)");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError::at({path, 0, key}, path + ": cannot read the " + what + " (read error)");
  return ss.str();
}

toml::table parse_toml(std::string_view text, const std::string& name) {
  try {
    return toml::parse(text, std::string_view(name));
  } catch (const toml::parse_error& e) {
    const int line = static_cast<int>(e.source().begin.line);
    throw InputError::at({name, line, ""},
                         name + ":" + std::to_string(line) + ": invalid TOML: " + std::string(e.description()));
  }
}

std::string describe_float(double x) {
  std::string s = format_number(x);
  if (std::isfinite(x) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string describe_node(const toml::node& n) {
  if (auto v = n.as_floating_point()) return format_number(v->get());
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_string()) return "\"" + v->get() + "\"";
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date/time";
}

TableReader::TableReader(const toml::table* table, std::string key_path, std::string file)
    : table_(table), path_(std::move(key_path)), file_(std::move(file)) {}

std::string TableReader::child_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

SourceLocation TableReader::where_node(const toml::node& n, std::string_view key) const {
  const auto& src = n.source();
  SourceLocation w{file_, static_cast<int>(src.begin.line), child_path(key)};
  if (src.path && !src.path->empty()) w.file = *src.path;
  return w;
}

SourceLocation TableReader::where(std::string_view key) const {
  if (table_ != nullptr) {
    if (const toml::node* n = table_->get(key)) return where_node(*n, key);
    return where_node(*table_, key);
  }
  return {file_, 0, child_path(key)};
}

bool TableReader::is_number(std::string_view key) const {
  if (table_ == nullptr) return false;
  const toml::node* n = table_->get(key);
  return n != nullptr && (n->is_floating_point() || n->is_integer());
}

bool TableReader::is_table(std::string_view key) const {
  if (table_ == nullptr) return false;
  const toml::node* n = table_->get(key);
  return n != nullptr && n->is_table();
}

bool TableReader::has(std::string_view key) const {
  return table_ != nullptr && table_->contains(key);
}

const toml::node* TableReader::get(std::string_view key) {
  if (table_ == nullptr) return nullptr;
  const toml::node* n = table_->get(key);
  if (n != nullptr) used_.emplace(key);
  return n;
}

std::optional<double> TableReader::optional_number(std::string_view key, const FieldSpec& domain) {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  double x;
  if (auto f = n->as_floating_point()) {
    x = f->get();
  } else if (auto i = n->as_integer()) {
    x = static_cast<double>(i->get());
  } else {
    throw InputError(where_node(*n, key), domain.expected_number(), describe_node(*n));
  }
  if (!domain.contains(x)) throw InputError(where_node(*n, key), domain.expected_number(), format_number(x));
  return x;
}

double TableReader::number(std::string_view key, double fallback, const FieldSpec& domain) {
  return optional_number(key, domain).value_or(fallback);
}

std::optional<long> TableReader::optional_integer(std::string_view key, const FieldSpec& domain) {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const std::string expected = domain.expected_integer();
  auto i = n->as_integer();
  if (!i && n->is_floating_point())  // 1.0 is a float in TOML: say so, not "got 1"
    throw InputError(where_node(*n, key), expected, "the float " + describe_float(n->as_floating_point()->get()));
  if (!i) throw InputError(where_node(*n, key), expected, describe_node(*n));
  const long x = static_cast<long>(i->get());
  if (!domain.contains(static_cast<double>(x)) || (domain.accepts != nullptr && !domain.accepts({{static_cast<double>(x)}, x})))
    throw InputError(where_node(*n, key), expected, std::to_string(x));
  return x;
}

long TableReader::integer(std::string_view key, long fallback, const FieldSpec& domain) {
  return optional_integer(key, domain).value_or(fallback);
}

std::string TableReader::string(std::string_view key, std::string fallback) {
  const toml::node* n = get(key);
  if (n == nullptr) return fallback;
  auto s = n->as_string();
  if (!s) throw InputError(where_node(*n, key), "a string", describe_node(*n));
  return s->get();
}

bool TableReader::boolean(std::string_view key, bool fallback) {
  const toml::node* n = get(key);
  if (n == nullptr) return fallback;
  auto b = n->as_boolean();
  if (!b) throw InputError(where_node(*n, key), "true or false", describe_node(*n));
  return b->get();
}

std::string TableReader::choice(std::string_view key, std::string fallback,
                                const std::vector<std::string>& names) {
  std::string expected = "one of";
  for (std::size_t i = 0; i < names.size(); ++i) expected += (i ? ", \"" : " \"") + names[i] + "\"";
  const toml::node* n = get(key);
  if (n == nullptr) return fallback;
  auto s = n->as_string();
  if (!s) throw InputError(where_node(*n, key), expected, describe_node(*n));
  for (const auto& name : names)
    if (s->get() == name) return name;
  throw InputError(where_node(*n, key), expected, describe_node(*n));
}

std::optional<std::vector<double>> TableReader::optional_numbers(std::string_view key, int size,
                                                                 const FieldSpec& domain) {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const std::string expected = domain.expected_numbers(size);
  auto a = n->as_array();
  if (!a) throw InputError(where_node(*n, key), expected, describe_node(*n));
  if ((size >= 0 && a->size() != static_cast<std::size_t>(size)) || a->empty())
    throw InputError(where_node(*n, key), expected, std::to_string(a->size()) + " entries");
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    double x;
    if (auto f = e.as_floating_point()) {
      x = f->get();
    } else if (auto iv = e.as_integer()) {
      x = static_cast<double>(iv->get());
    } else {
      throw InputError(where_node(*n, key), expected, "entry " + std::to_string(i) + " = " +
                                                          describe_node(e));
    }
    if (!domain.contains(x))
      throw InputError(where_node(*n, key), expected,
                       "entry " + std::to_string(i) + " = " + format_number(x));
    out.push_back(x);
  }
  return out;
}

std::vector<double> TableReader::numbers(std::string_view key, std::vector<double> fallback,
                                         int size, const FieldSpec& domain) {
  auto v = optional_numbers(key, size, domain);
  return v ? *v : fallback;
}

TableReader TableReader::table(std::string_view key) {
  const toml::node* n = get(key);
  if (n == nullptr) return TableReader(nullptr, child_path(key), file_);
  auto t = n->as_table();
  if (!t) throw InputError(where_node(*n, key), "a table", describe_node(*n));
  return TableReader(t, child_path(key), file_);
}

std::vector<std::string> TableReader::strings(std::string_view key, std::vector<std::string> fallback,
                                              bool allow_empty) {
  const toml::node* n = get(key);
  if (n == nullptr) return fallback;
  const std::string expected = allow_empty ? "an array of strings" : "a non-empty array of strings";
  auto a = n->as_array();
  if (!a) throw InputError(where_node(*n, key), expected, describe_node(*n));
  if (a->empty() && !allow_empty) throw InputError(where_node(*n, key), expected, "an empty array");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    auto s = a->get(i)->as_string();
    if (!s) throw InputError(where_node(*n, key), expected, "entry " + std::to_string(i) + " = " + describe_node(*a->get(i)));
    out.push_back(s->get());
  }
  return out;
}

std::vector<TableReader> TableReader::tables(std::string_view key) {
  std::vector<TableReader> out;
  const toml::node* n = get(key);
  if (n == nullptr) return out;
  auto a = n->as_array();
  if (!a || a->empty()) throw InputError(where_node(*n, key), "one or more [[" + child_path(key) + "]] tables", describe_node(*n));
  for (std::size_t i = 0; i < a->size(); ++i) {
    auto t = a->get(i)->as_table();
    if (!t) throw InputError(where_node(*n, key), "an array of tables", "entry " + std::to_string(i) + " = " + describe_node(*a->get(i)));
    out.emplace_back(t, child_path(key) + "[" + std::to_string(i) + "]", file_);
  }
  return out;
}

std::vector<std::string> TableReader::keys() const {
  std::vector<std::string> out;
  if (table_ == nullptr) return out;
  for (const auto& [k, node] : *table_) out.emplace_back(k.str());
  return out;
}

void TableReader::finish() const {
  if (table_ == nullptr) return;
  for (const auto& [k, node] : *table_) {
    if (used_.find(k.str()) == used_.end())
      throw InputError(where_node(node, k.str()), "a known key (see docs/study-file.md)",
                       "unknown key '" + std::string(k.str()) + "'");
  }
}

}  // namespace chaintune::io
