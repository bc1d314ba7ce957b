#pragma once
// Edits of a study's parsed TOML before it is read: --set overrides and the values a template
// sets (study_overrides.cc), and the reading of the edited tree into a StudyFile
// (study_sections.cc). Private to io.

#include <string>

#include <toml++/toml.h>

#include "chaintune/io/study_file.h"

namespace chaintune::io::detail {

// One "key.path=value" override (a TOML value) merged into root; setting controller.k removes
// p and q, and the reverse, so that an override never leaves both forms.
void apply_override(toml::table& root, const std::string& text);
// root[path] (dotted, with an optional [i] at the end) set to x, tables created as needed; an
// integer stays an integer where x is whole.
void set_number(toml::table& root, const std::string& path, double x);

// Every section of a study, checked; `name` is the file messages name, relative CSV paths
// resolve from `base_dir`.
[[nodiscard]] StudyFile read_study(const toml::table& root, const std::string& name, const std::string& base_dir);

}  // namespace chaintune::io::detail
