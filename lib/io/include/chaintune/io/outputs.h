#pragma once
// Results on disk: an output folder whose files are written atomically, summary.json and
// trajectory.csv (INTERFACE.md).

#include <nlohmann/json.hpp>
#include <string>

#include "chaintune/sim/simulator.h"

namespace chaintune::io {

class OutputDir {
 public:
  // Refuses (InputError) an existing non-empty folder unless `force`, or a path that is a file.
  // Creates nothing: call it before the work so that bad input leaves nothing behind.
  static void check(const std::string& dir, bool force);

  // Creates the folder (and parents) if missing.
  explicit OutputDir(std::string dir);

  // Writes `name` atomically: a temporary file in the folder, then a rename.
  void write(const std::string& name, const std::string& content) const;
  [[nodiscard]] const std::string& path() const { return dir_; }

 private:
  std::string dir_;
};

// summary.json of `simulate`.
[[nodiscard]] nlohmann::json summary_json(const sim::Study& study, const sim::RunSummary& run);

// trajectory.csv: header row, then one row per logged sample.
[[nodiscard]] std::string trajectory_csv(const sim::TrajectoryLog& log);

// A few lines for a person (what `chaintune simulate` prints).
[[nodiscard]] std::string summary_text(const sim::Study& study, const sim::RunSummary& run);

}  // namespace chaintune::io
