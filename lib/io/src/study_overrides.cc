// The edits of a study's parsed TOML (study_edits.h): --set overrides, and the values a
// template sets.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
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

// The element a path names: an entry of any array by its 0-based index, "target.omega[1]", or
// a gain's entry by its flat name, "controller.sub2.l1" (l_i 1-based, beta_i 0-based, as the
// paper writes them; control::gain_entry).
struct Element {
  std::string keys;  // the array's key path
  std::size_t index = 0;
};
std::optional<Element> element_of(const std::string& path, const SourceLocation& where) {
  // A quoted key may hold brackets: 'vary."actuator.tau_max[0]".hi' names a key, not an element.
  if (path.find_first_of("\"'") != std::string::npos) return std::nullopt;
  if (const auto open = path.find('['); open != std::string::npos) {
    const std::string digits = path.back() == ']' ? path.substr(open + 1, path.size() - open - 2) : "";
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(where, "an index of whole-number digits at the end, like target.omega[1]", "'" + path + "'");
    return Element{path.substr(0, open), std::stoul(digits)};
  }
  for (const std::string_view sub : {std::string_view("controller.sub1."), std::string_view("controller.sub2.")})
    if (path.starts_with(sub))
      if (const auto e = control::gain_entry(std::string_view(path).substr(sub.size())))
        return Element{std::string(sub).append(e->key), e->entry};
  return std::nullopt;
}

void require_bare_keys(const std::string& keys, const SourceLocation& where, const std::string& path) {
  std::string_view rest = keys;
  while (true) {
    const auto dot = rest.find('.');
    if (!is_bare_key(rest.substr(0, dot)))
      throw InputError(where, "a dotted key path of bare keys (letters, digits, _ and -)", "'" + path + "'");
    if (dot == std::string_view::npos) return;
    rest = rest.substr(dot + 1);
  }
}

// The array an element indexes, tables made on the way; absent from the file, it is the study's
// default (`defaults`), so that one entry of a default array can be set.
toml::array& array_at(toml::table& root, const Element& e, const ArrayDefaults& defaults, const SourceLocation& where) {
  toml::table* t = &root;
  std::string_view rest = e.keys;
  while (true) {
    const auto dot = rest.find('.');
    const std::string key(rest.substr(0, dot));
    if (dot == std::string_view::npos) {
      // Absent, or one number for every entry (tau_max = 6.0): the array as the study has it.
      const toml::node* given = t->get(key);
      if ((given == nullptr || given->is_number()) && defaults)
        if (std::optional<toml::array> d = defaults(e.keys)) t->insert_or_assign(key, std::move(*d));
      toml::node* existing = t->get(key);
      if (existing == nullptr || !existing->is_array())
        throw InputError(where, "an array in the study to index", existing ? describe_node(*existing) : "nothing");
      toml::array& a = *existing->as_array();
      if (e.index >= a.size())
        throw InputError(where, "an index below " + std::to_string(a.size()) + " (" + e.keys + " has " +
                                    std::to_string(a.size()) + " entries)",
                         std::to_string(e.index));
      return a;
    }
    rest = rest.substr(dot + 1);
    if (!t->contains(key)) t->insert(key, toml::table{});
    toml::node* next = t->get(key);
    if (!next->is_table()) throw InputError(where, "'" + key + "' to be a table", describe_node(*next));
    t = next->as_table();
  }
}

// `value` as exactly one TOML value (a bare word is a string: --set simulation.mode=continuous),
// so that nothing else (a newline and a table header, a second key) rides along: the literal
// and its parse ("v = literal"); none when it is not one.
std::optional<std::pair<std::string, toml::table>> one_value(const std::string& value) {
  const auto parse = [](const std::string& literal) -> std::optional<std::pair<std::string, toml::table>> {
    try {
      toml::table t = toml::parse("v = " + literal, std::string_view("--set"));
      if (t.size() == 1) return std::make_pair(literal, std::move(t));
    } catch (const toml::parse_error&) {
    }
    return std::nullopt;
  };
  if (auto v = parse(value)) return v;
  if (is_bare_key(value)) return parse("\"" + value + "\"");
  return std::nullopt;
}

// A key path's keys, bare or quoted ('montecarlo.vary."initial.e1".hi'), as TOML reads them;
// none when it is not one.
std::optional<std::vector<std::string>> key_segments(const std::string& path) {
  toml::table t;
  try {
    t = toml::parse(path + " = 0", std::string_view("--set"));
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
  std::vector<std::string> keys;
  const toml::table* at = &t;
  while (true) {
    if (at->size() != 1) return std::nullopt;
    const toml::table* next = nullptr;
    for (const auto& [key, node] : *at) {  // the one key (toml++'s iterator holds the pair)
      keys.emplace_back(key.str());
      next = node.as_table();
    }
    if (next == nullptr) return keys;
    at = next;
  }
}

// Setting a table's `type` to another type drops the keys of the old one (its list's) that the
// new one does not have, so that a study's target or disturbance can change type
// (target.type="lane_change" on a sinusoid) and keys both types share stay, whatever the order
// of the overrides. The old type is the file's, or the default type when it writes none.
void drop_old_type_keys(toml::table* table, const std::vector<std::string>& keys, const toml::node& value) {
  if (table == nullptr || keys.back() != "type" || !value.is_string()) return;
  std::string section;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) section.append(i ? "." : "").append(keys[i]);
  const std::vector<std::string_view> kept = type_keys(section, value.as_string()->get());
  for (const std::string_view key : type_keys(section, (*table)["type"].value<std::string>()))
    if (key != "type" && std::find(kept.begin(), kept.end(), key) == kept.end()) table->erase(key);
}

// k and p, q are one quantity in two spellings (control::degree_fields(), k first): setting one
// spelling in `controller` drops the other the file may give.
void one_degree_spelling(toml::table* controller, std::string_view key) {
  const auto degree = control::degree_fields();
  if (controller == nullptr || find_field(degree, key) == nullptr) return;
  const bool is_k = key == degree[0].key;
  for (const Field<control::DegreeKeys>& f : degree)
    if ((f.key == degree[0].key) != is_k) controller->erase(f.key);
}

}  // namespace

void apply_override(toml::table& root, const std::string& text, const ArrayDefaults& defaults) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError({"--set", 1, text}, "key.path=value", "'" + text + "' (no '=')");
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const SourceLocation where{"--set", 1, path};
  auto single = one_value(value);
  if (!single) throw InputError(where, "one TOML value", "'" + value + "'");
  toml::node& parsed = *single->second.get("v");
  if (const std::optional<Element> e = element_of(path, where)) {
    require_bare_keys(e->keys, where, path);
    toml::array a = array_at(root, *e, defaults, where);
    a.replace(a.begin() + static_cast<std::ptrdiff_t>(e->index), std::move(parsed));
    // The whole array is the override's now: merged as `keys = [...]` from "--set", so that
    // errors about it name the override.
    std::ostringstream literal;
    literal << toml::table{{"v", std::move(a)}};
    merge(root, toml::parse(e->keys + literal.str().substr(literal.str().find(" = ")), std::string_view("--set")));
    return;
  }
  const std::optional<std::vector<std::string>> keys = key_segments(path);
  if (!keys) throw InputError(where, "a dotted key path of bare keys (letters, digits, _ and -) or quoted keys", "'" + path + "'");
  // Where the path leads in the study so far: the table that holds its last key, and the node
  // there (null once the path leaves the study).
  toml::table* parent = nullptr;
  toml::node* at = &root;
  for (const std::string& key : *keys) {
    if (!at->is_table()) throw InputError(where, "a table on the way to the key", describe_node(*at));
    parent = at->as_table();
    at = parent->get(key);
    if (at == nullptr) {
      if (&key != &keys->back()) parent = nullptr;
      break;
    }
  }
  if (at != nullptr && at->is_table() && !parsed.is_table())
    throw InputError(where, "a key that holds a value, not a table", "a table");
  if (keys->size() == 2 && (*keys)[0] == "controller") one_degree_spelling(parent, (*keys)[1]);
  drop_old_type_keys(parent, *keys, parsed);
  // A table value (an inline table) replaces the table there whole: `tune.free={ k = [...] }`
  // frees only k, `montecarlo.vary."initial.e1"={ dist = "normal", ... }` is that distribution.
  if (at != nullptr && parsed.is_table()) parent->erase(keys->back());
  // The value under its key path, as the file would nest it; new nodes keep their source
  // (file "--set", line 1), so later errors about them name the override.
  merge(root, toml::parse(path + " = " + single->first, std::string_view("--set")));
}

std::string canonical_key(const std::string& path) {
  try {
    if (const std::optional<Element> e = element_of(path, {})) return e->keys + "[" + std::to_string(e->index) + "]";
  } catch (const InputError&) {  // not an element: the loader names it
  }
  return path;
}

void set_number(toml::table& root, const std::string& path, double x, const ArrayDefaults& defaults) {
  const SourceLocation where{"", 0, path};
  if (const std::optional<Element> e = element_of(path, where)) {
    toml::array& a = array_at(root, *e, defaults, where);
    a.replace(a.begin() + static_cast<std::ptrdiff_t>(e->index), x);
    return;
  }
  toml::table* t = &root;
  std::string_view rest = path;
  while (true) {
    const auto dot = rest.find('.');
    const std::string key(rest.substr(0, dot));
    if (dot == std::string_view::npos) {
      if (t != &root && path == "controller." + key) one_degree_spelling(t, key);  // a drawn k replaces p, q
      toml::node* existing = t->get(key);
      if (existing != nullptr && existing->is_integer() && x == std::floor(x))
        t->insert_or_assign(key, static_cast<std::int64_t>(x));  // an integer stays an integer
      else
        t->insert_or_assign(key, x);
      return;
    }
    rest = rest.substr(dot + 1);
    if (!t->contains(key)) t->insert(key, toml::table{});
    toml::node* next = t->get(key);
    if (!next->is_table()) throw InputError(where, "'" + key + "' to be a table", describe_node(*next));
    t = next->as_table();
  }
}

}  // namespace chaintune::io::detail
