#pragma once
// Study files (TOML): strict loading with `--set key.path=value` overrides, and the resolved
// form (every default filled in) that repeats a run exactly. Keys: docs/study-file.md.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/montecarlo/options.h"
#include "chaintune/sim/study.h"
#include "chaintune/tune/options.h"
#include "chaintune/verify/options.h"

namespace chaintune::io {

// Everything a study file holds: the closed loop, and the options of each command.
struct StudyFile {
  sim::Study study;
  verify::Options verify;  // [verify]
  std::optional<tune::Options> tune;  // [tune], when the file has one
  std::optional<montecarlo::Options> montecarlo;  // [montecarlo], when the file has one
  // [tune.sampled.vary], when given; otherwise tune.sampled draws [montecarlo.vary].
  std::vector<montecarlo::Varied> tune_sampled_vary;
};

// A study file kept as its TOML, so that samples can be made from it: each is the file with
// some keys set to drawn values, loaded (and so validated) exactly as a file would be.
class StudyTemplate {
 public:
  [[nodiscard]] static StudyTemplate load(const std::string& path,
                                          const std::vector<std::string>& overrides = {});
  // From a study's text: `name` is the file messages name, relative paths resolve from base_dir.
  [[nodiscard]] static StudyTemplate parse(std::string_view text, const std::string& name,
                                           const std::vector<std::string>& overrides, const std::string& base_dir);
  [[nodiscard]] const StudyFile& nominal() const { return nominal_; }
  [[nodiscard]] const std::string& name() const { return name_; }  // the file, as messages name it
  // keys: "initial.e1", "actuator.tau_max[1]", "controller.sub2.l1", ... (an element of an
  // array the file does not give starts from its default). Throws InputError when the values
  // make a study the loader refuses (a draw outside a key's domain, an unknown key).
  [[nodiscard]] StudyFile with(const std::vector<std::string>& keys, const std::vector<double>& values) const;

 private:
  std::shared_ptr<const void> root_;      // the parsed TOML (toml::table), shared between copies
  std::shared_ptr<const void> resolved_;  // the nominal study resolved (toml::table)
  std::string name_, base_dir_;
  StudyFile nominal_;
};

[[nodiscard]] StudyFile load_study_file(const std::string& path,
                                        const std::vector<std::string>& overrides = {});
// A study file's text, as load_study_file reads it (InputError naming the file when it cannot).
[[nodiscard]] std::string read_study_text(const std::string& path);
[[nodiscard]] StudyFile parse_study_file(std::string_view text, const std::string& name,
                                         const std::vector<std::string>& overrides = {},
                                         const std::string& base_dir = ".");

// Loads and validates a study file. `overrides` are "key.path=value" strings whose values are
// TOML values ("0.002", "\"rk78\"", "[1, 2]"). Throws InputError with
// "FILE:LINE: key.path: expected ..., got ..." on any problem.
[[nodiscard]] sim::Study load_study(const std::string& path,
                                    const std::vector<std::string>& overrides = {});

// The same from text; `name` is used in messages, relative CSV paths resolve from `base_dir`.
[[nodiscard]] sim::Study parse_study(std::string_view text, const std::string& name,
                                     const std::vector<std::string>& overrides = {},
                                     const std::string& base_dir = ".");

// The gains and the law as `--set` overrides (controller.law, controller.k or p, q, and every key
// of controller.sub1/sub2), which give a study these gains: how a design found on one study (the
// tuner's) is run on another (a Monte Carlo study of the same scenario). Beta is written when the
// gains give it explicitly; a beta the other study gives explicitly stays (there is no override
// that removes a key), so carry gains between studies whose beta follows (7), or give it.
[[nodiscard]] std::vector<std::string> gain_overrides(const control::Theorem5Gains& gains,
                                                      control::Law law = control::Law::kTheorem5);
// The same from a study file: its gains and law.
[[nodiscard]] std::vector<std::string> gain_overrides_from(const std::string& study_path);

// The study as TOML with every key written out; load_study of it gives the same study.
[[nodiscard]] std::string resolved_study_toml(const StudyFile& file);
[[nodiscard]] std::string resolved_study_toml(const sim::Study& study);

// The key tables of docs/study-file.md, generated from the field lists: each follows a line
// "<!-- fields NAME -->" there (a test checks them; tests/io/field_tables rewrites them).
struct FieldTable {
  std::string name;      // "simulation", "target.sinusoid", "controller.sub", ...
  std::string markdown;
};
[[nodiscard]] std::vector<FieldTable> field_tables();

}  // namespace chaintune::io
