#pragma once
// Edits of a study's parsed TOML before it is read: --set overrides and the values a template
// sets (study_overrides.cc), and the reading of the edited tree into a StudyFile
// (study_sections.cc). Private to io.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "chaintune/io/study_file.h"

namespace chaintune::io::detail {

// The study's value of an array key path ("controller.sub2.l") with every default filled in,
// for an element override of an array the file does not give; none when there is none.
using ArrayDefaults = std::function<std::optional<toml::array>(const std::string& keys)>;

// One "key.path=value" override (a TOML value) merged into root. The path may name one element
// of an array: "target.omega[1]" (0-based), or a gain's entry by its flat name,
// "controller.sub2.l1". Setting controller.k removes p and q, and the reverse, so that an
// override never leaves both forms; setting a `type` to another drops the old type's keys.
void apply_override(toml::table& root, const std::string& text, const ArrayDefaults& defaults = {});
// root[path] (dotted, or an element as above) set to x, tables created as needed; an integer
// stays an integer where x is whole.
void set_number(toml::table& root, const std::string& path, double x, const ArrayDefaults& defaults = {});

// A varied key in one spelling: "target.omega[01]" and "target.omega[1]", or
// "controller.sub2.l1" and "controller.sub2.l[0]", vary one quantity.
[[nodiscard]] std::string canonical_key(const std::string& path);

// The keys of the type a section had ("target", "disturbance.d1"; none: the default type),
// from its list: what a change of its `type` drops.
[[nodiscard]] std::vector<std::string_view> type_keys(std::string_view section, const std::optional<std::string>& type);

// Every section of a study, checked; `name` is the file messages name, relative CSV paths
// resolve from `base_dir`.
[[nodiscard]] StudyFile read_study(const toml::table& root, const std::string& name, const std::string& base_dir);

}  // namespace chaintune::io::detail
