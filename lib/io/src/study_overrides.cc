// The edits of a study's parsed TOML (study_edits.h): --set overrides, and the values a
// template sets.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "chaintune/control/gains.h"
#include "study_edits.h"
#include "toml_reader.h"

namespace chaintune::io::detail {

namespace {

bool is_bare_key(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// Merges `from` into `into`: tables merge key by key, anything else replaces. Nodes that are
// new keep their source (file "--set", line 1), so later errors about them name the override.
void merge(toml::table& into, toml::table&& from) {
  for (auto&& [key, node] : from) {
    toml::node* existing = into.get(key);
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      merge(*existing->as_table(), std::move(*node.as_table()));
    } else {
      into.insert_or_assign(key, std::move(node));
    }
  }
}

}  // namespace

// --set key.path=value: the value is exactly one TOML value (a bare word is a string), so
// nothing else (a newline and a table header, a second key) can ride along.
void apply_override(toml::table& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError({"--set", 1, text}, "key.path=value", "'" + text + "' (no '=')");
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  std::string_view rest = path;
  toml::node* at = &root;  // where the path leads in the study so far (null once it leaves)
  while (true) {
    const auto dot = rest.find('.');
    const std::string_view key = rest.substr(0, dot);
    if (!is_bare_key(key))
      throw InputError({"--set", 1, path}, "a dotted key path of bare keys (letters, digits, _ and -)",
                       "'" + path + "'");
    if (at != nullptr) {
      if (!at->is_table())
        throw InputError({"--set", 1, path}, "a table on the way to the key", describe_node(*at));
      at = at->as_table()->get(key);
    }
    if (dot == std::string_view::npos) break;
    rest = rest.substr(dot + 1);
  }
  if (at != nullptr && at->is_table())
    throw InputError({"--set", 1, path}, "a key that holds a value, not a table", "a table");
  auto parse_one = [&path](const std::string& literal) -> std::optional<toml::table> {
    try {
      toml::table t = toml::parse(path + " = " + literal, std::string_view("--set"));
      return t;
    } catch (const toml::parse_error&) {
      return std::nullopt;
    }
  };
  // The value alone must parse as "v = value" into exactly one key: one value, nothing else.
  std::optional<toml::table> single;
  try {
    single = toml::parse("v = " + value, std::string_view("--set"));
  } catch (const toml::parse_error&) {
  }
  std::optional<toml::table> snippet;
  if (single && single->size() == 1) {
    snippet = parse_one(value);
  } else if (!single && is_bare_key(value)) {
    snippet = parse_one("\"" + value + "\"");  // a bare word: --set simulation.mode=continuous
  }
  if (!snippet) throw InputError({"--set", 1, path}, "one TOML value", "'" + value + "'");
  // k and p, q are one quantity in two spellings (control::degree_fields(), k first): overriding
  // one spelling drops the other the file may give.
  constexpr std::string_view kController = "controller.";
  const auto degree = control::degree_fields();
  toml::table* c = root["controller"].as_table();
  if (c != nullptr && path.starts_with(kController) && find_field(degree, path.substr(kController.size())) != nullptr) {
    const bool is_k = path.substr(kController.size()) == degree[0].key;
    for (const Field<control::DegreeKeys>& f : degree)
      if ((f.key == degree[0].key) != is_k) c->erase(f.key);
  }
  merge(root, std::move(*snippet));
}

// Sets root[path] (dotted, with an optional [i] at the end) to x, creating tables as needed.
void set_number(toml::table& root, const std::string& path, double x) {
  std::string keys = path;
  std::optional<std::size_t> index;
  if (const auto open = keys.find('['); open != std::string::npos && keys.back() == ']') {
    const std::string digits = keys.substr(open + 1, keys.size() - open - 2);
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
      throw InputError({"", 0, path}, "an index of whole-number digits, like target.omega[1]", "'[" + digits + "]'");
    index = std::stoul(digits);
    keys = keys.substr(0, open);
  }
  toml::table* t = &root;
  std::string_view rest = keys;
  while (true) {
    const auto dot = rest.find('.');
    const std::string key(rest.substr(0, dot));
    if (dot == std::string_view::npos) {
      toml::node* existing = t->get(key);
      const bool integer = existing != nullptr && existing->is_integer() && x == std::floor(x);
      if (!index) {
        if (integer)
          t->insert_or_assign(key, static_cast<std::int64_t>(x));
        else
          t->insert_or_assign(key, x);
        return;
      }
      if (existing == nullptr || !existing->is_array())
        throw InputError({"", 0, path}, "an array in the study to index", existing ? describe_node(*existing) : "nothing");
      toml::array& a = *existing->as_array();
      if (*index >= a.size()) throw InputError({"", 0, path}, "an index below " + std::to_string(a.size()), std::to_string(*index));
      a.replace(a.begin() + static_cast<std::ptrdiff_t>(*index), x);
      return;
    }
    rest = rest.substr(dot + 1);
    if (!t->contains(key)) t->insert(key, toml::table{});
    toml::node* next = t->get(key);
    if (!next->is_table()) throw InputError({"", 0, path}, "'" + key + "' to be a table", describe_node(*next));
    t = next->as_table();
  }
}

}  // namespace chaintune::io::detail
