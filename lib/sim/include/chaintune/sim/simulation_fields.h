#pragma once
// The keys of a study's [simulation] section, each defined once: its name, unit, domain,
// default (a default-constructed SimulationOptions) and meaning, and how it reads and writes
// SimulationOptions. The study loader, the resolved-study writer, validate() and the table of
// docs/study-file.md (generated from simulation_fields_markdown(), checked by a test) all follow
// this list. Conditions between keys (a whole number of periods, step budgets, continuous mode
// with the oracle sign) stay where they are checked, named in `note`.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/sim/study.h"

namespace chaintune::sim {

struct SimulationField {
  enum class Kind { kNumber, kInteger, kChoice };
  std::string_view key, unit;
  Kind kind;
  double lo, hi;             // kNumber, kInteger: the domain
  bool lo_open, hi_open;     //   (open or closed ends; an infinite end is open)
  std::span<const std::string_view> choices;  // kChoice: the names, in the enum's order
  std::string_view note;     // what the domain column adds (conditions between keys)
  std::string_view meaning;  // the docs' description (Markdown)
  double (*get)(const SimulationOptions&);  // the value (a choice: its index)
  void (*set)(SimulationOptions&, double);

  [[nodiscard]] bool contains(double x) const;
  // The domain as the docs and the errors state it: "> 0", "integer 1..10000", "\"a\", \"b\"".
  [[nodiscard]] std::string domain() const;
  // The default as a study file writes it.
  [[nodiscard]] std::string default_text() const;
};

[[nodiscard]] std::span<const SimulationField> simulation_fields();
// The table of docs/study-file.md's [simulation] section.
[[nodiscard]] std::string simulation_fields_markdown();

}  // namespace chaintune::sim
