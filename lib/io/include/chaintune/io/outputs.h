#pragma once
// Results on disk: a command's output files written as one set (OutputSet), summary.json and
// trajectory.csv (docs/outputs.md).

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "chaintune/sim/simulator.h"

namespace chaintune::io {

// One command's output files, written into a fresh temporary folder beside the output folder
// and moved into it only when all of them are complete, so that an interrupted or failed run
// never leaves a set that looks whole: without a commit (an exception, a write error, a full
// disk) the temporary folder is removed and an earlier run's outputs are untouched. Temporary
// names are unique per process, thread and object, so concurrent writers never collide.
// An exclusive lock on an output folder while a run writes into it: a second run on the same
// folder, in any process and under any TMPDIR or user, is refused (InputError naming the
// folder) instead of interleaving with the first. The lock is an flock on a file
// `.chaintune-lock-<hash of the folder's real path>` in the folder's nearest existing ancestor
// (its parent, once that exists); the file is removed when the object ends (or the lock ends
// with the process).
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
  std::string file_;
};

// The real path of `p` (absolute, symlinks resolved as far as the path exists, no "." or ".."
// and no trailing separator), so that two spellings of one folder compare equal.
[[nodiscard]] std::string real_path(const std::string& p);
// True when `inner` is `outer` or lies below it, compared as real paths.
[[nodiscard]] bool is_within(const std::string& inner, const std::string& outer);

class OutputSet {
 public:
  // Refuses (InputError) an empty path, a path that is a file, an existing non-empty folder
  // unless `force`, and a folder that is, or holds, one of `inputs` (the files the run reads:
  // --force would replace or remove them), compared as real paths. Creates nothing: call it
  // before the work so that bad input leaves nothing behind.
  static void check(const std::string& dir, bool force, const std::vector<std::string>& inputs = {});
  // For a command that replaces the folder whole (pipeline): refuses also the working
  // directory, a folder that holds it, and the root.
  static void check_replaceable(const std::string& dir);

  // Creates the temporary folder (and the output folder's parents, if missing).
  explicit OutputSet(std::string dir);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Writes `name` into the temporary folder; throws std::runtime_error on a write error.
  void write(const std::string& name, const std::string& content);
  // The temporary path of `name`, for a file the caller streams (trajectory.csv); the caller
  // checks its own stream and calls add() once the file is complete.
  [[nodiscard]] std::string staging_path(const std::string& name) const;
  void add(const std::string& name);

  // Moves the files into the folder. A new folder is renamed into place whole (atomic). Into
  // an existing one (--force), the old copies of every name in `replaces` (and of the files
  // written) are removed first, then the new files moved in in the order written, so the
  // last one written (summary.json, verify.json) is the marker that the set is complete.
  void commit(const std::vector<std::string>& replaces = {});
  [[nodiscard]] const std::string& path() const { return dir_; }

 private:
  std::string dir_, staging_;
  std::vector<std::string> files_;  // in the order written
  bool committed_ = false;
};

// A file written in pieces through a buffer (trajectory.csv as the run makes its rows).
class BufferedFile {
 public:
  explicit BufferedFile(const std::string& path);  // throws std::runtime_error if not created
  ~BufferedFile();
  BufferedFile(const BufferedFile&) = delete;
  BufferedFile& operator=(const BufferedFile&) = delete;
  // Append to buffer(), then call written(): it flushes once the buffer is large.
  [[nodiscard]] std::string& buffer() { return buffer_; }
  void written();
  // Flushes and closes; throws std::runtime_error naming the file if any write failed.
  void close();

 private:
  void flush();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  bool failed_ = false;
};

// summary.json of `simulate`, with the run's warnings (sim::diagnose).
[[nodiscard]] nlohmann::json summary_json(const sim::Study& study, const sim::RunSummary& run,
                                          const std::vector<std::string>& warnings);
[[nodiscard]] std::string summary_json_text(const sim::Study& study, const sim::RunSummary& run,
                                            const std::vector<std::string>& warnings);  // the file's text

// trajectory.csv: header row, then one row per logged sample (numbers as std::to_chars
// writes them: the shortest text that reads back to the same double).
[[nodiscard]] std::string trajectory_csv(const sim::TrajectoryLog& log);
[[nodiscard]] std::string_view trajectory_csv_header();
// A trajectory row's cells, in the header's order.
inline constexpr std::size_t kTrajectoryColumns = 34;
[[nodiscard]] std::array<double, kTrajectoryColumns> trajectory_values(const sim::TrajectoryRow& row);
void append_trajectory_row(std::string& out, const sim::TrajectoryRow& row);

// A few lines for a person (what `chaintune simulate` prints).
[[nodiscard]] std::string summary_text(const sim::Study& study, const sim::RunSummary& run,
                                       const std::vector<std::string>& warnings);

}  // namespace chaintune::io
