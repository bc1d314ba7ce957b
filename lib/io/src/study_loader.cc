// The study file's public readers (study_file.h): a file or a text, with --set overrides, and
// the template a class's samples are made from. The edits and the sections are in
// study_overrides.cc and study_sections.cc.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "chaintune/io/study_file.h"
#include "study_edits.h"
#include "toml_reader.h"

namespace chaintune::io {

namespace {

namespace fs = std::filesystem;
using detail::read_study;

// The array at `keys` in a resolved study (none when it holds none there).
std::optional<toml::array> array_in(const toml::table& resolved, const std::string& keys) {
  const toml::node* n = resolved.at_path(keys).node();
  if (n == nullptr || !n->is_array()) return std::nullopt;
  return *n->as_array();
}

// An array's value in a study (`root` read and written resolved): the default an element
// override of an array the file does not give starts from.
std::optional<toml::array> resolved_array(const toml::table& root, const std::string& name, const std::string& base_dir,
                                          const std::string& keys) {
  return array_in(toml::parse(resolved_study_toml(read_study(root, name, base_dir))), keys);
}

toml::table parse_root(std::string_view text, const std::string& name, const std::vector<std::string>& overrides,
                       const std::string& base_dir) {
  toml::table root = parse_toml(text, name);
  for (const auto& o : overrides)
    detail::apply_override(root, o, [&](const std::string& keys) { return resolved_array(root, name, base_dir, keys); });
  return root;
}

std::string read_text(const std::string& path) { return read_input_file(path, "study file", "STUDY"); }

std::string parent_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

StudyFile parse_study_file(std::string_view text, const std::string& name,
                           const std::vector<std::string>& overrides, const std::string& base_dir) {
  return read_study(parse_root(text, name, overrides, base_dir), name, base_dir);
}

StudyTemplate StudyTemplate::parse(std::string_view text, const std::string& name,
                                   const std::vector<std::string>& overrides, const std::string& base_dir) {
  StudyTemplate t;
  t.name_ = name;
  t.base_dir_ = base_dir;
  auto root = std::make_shared<toml::table>(parse_root(text, name, overrides, base_dir));
  t.nominal_ = read_study(*root, t.name_, t.base_dir_);
  t.root_ = root;
  // The nominal study resolved: the defaults of the arrays a sample sets one entry of.
  t.resolved_ = std::make_shared<toml::table>(toml::parse(resolved_study_toml(t.nominal_)));
  return t;
}

StudyTemplate StudyTemplate::load(const std::string& path, const std::vector<std::string>& overrides) {
  return parse(read_text(path), path, overrides, parent_of(path));
}

StudyFile StudyTemplate::with(const std::vector<std::string>& keys, const std::vector<double>& values) const {
  toml::table root = *static_cast<const toml::table*>(root_.get());
  const auto& resolved = *static_cast<const toml::table*>(resolved_.get());
  const detail::ArrayDefaults defaults = [&resolved](const std::string& path) { return array_in(resolved, path); };
  for (std::size_t j = 0; j < keys.size(); ++j) detail::set_number(root, keys[j], values[j], defaults);
  return read_study(root, name_, base_dir_);
}

std::string read_study_text(const std::string& path) { return read_text(path); }

StudyFile load_study_file(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_study_file(read_text(path), path, overrides, parent_of(path));
}

sim::Study parse_study(std::string_view text, const std::string& name,
                       const std::vector<std::string>& overrides, const std::string& base_dir) {
  return parse_study_file(text, name, overrides, base_dir).study;
}

std::vector<std::string> gain_overrides_from(const std::string& study_path) {
  const sim::Study s = load_study(study_path);
  return gain_overrides(s.gains, s.law);
}

sim::Study load_study(const std::string& path, const std::vector<std::string>& overrides) {
  return load_study_file(path, overrides).study;
}

}  // namespace chaintune::io
