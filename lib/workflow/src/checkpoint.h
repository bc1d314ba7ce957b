#pragma once
// Where a Monte Carlo run keeps its rows until it completes: a folder (.montecarlo.partial in
// the output folder, which resume continues) or memory (a run without an output folder, and
// tests). The rows are samples.csv's text: its header, then whole rows in sample order.

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

namespace chaintune::workflow {

class CheckpointStore {
 public:
  virtual ~CheckpointStore() = default;
  // A new checkpoint for the run `fingerprint` whose rows start with `header`.
  virtual void start(const std::string& fingerprint, const std::string& header) = 0;
  // The fingerprint of the checkpoint there is (none: no interrupted run).
  [[nodiscard]] virtual std::optional<std::string> fingerprint() const = 0;
  // The rows so far, up to the last whole row (a row cut by a kill is dropped, and made again:
  // the store drops it too before its next append, so a refused resume changes nothing).
  [[nodiscard]] virtual std::string rows() = 0;
  // Appends whole rows; they are in the store when this returns.
  virtual void append(const std::string& rows) = 0;
  // Closes the store (the run failed or completed; discard() may follow).
  virtual void close() {}
  // Removes the checkpoint.
  virtual void discard() = 0;
};

class MemoryCheckpoint final : public CheckpointStore {
 public:
  void start(const std::string& fingerprint, const std::string& header) override;
  [[nodiscard]] std::optional<std::string> fingerprint() const override { return fingerprint_; }
  [[nodiscard]] std::string rows() override;
  void append(const std::string& rows) override { rows_ += rows; }
  void discard() override;

 private:
  std::optional<std::string> fingerprint_;
  std::string rows_;
};

class FolderCheckpoint final : public CheckpointStore {
 public:
  // The checkpoint folder inside `out`.
  explicit FolderCheckpoint(const std::filesystem::path& out);
  ~FolderCheckpoint() override { close(); }
  void start(const std::string& fingerprint, const std::string& header) override;
  [[nodiscard]] std::optional<std::string> fingerprint() const override;
  [[nodiscard]] std::string rows() override;
  void append(const std::string& rows) override;
  void close() override;
  void discard() override;
  [[nodiscard]] std::string rows_path() const { return (dir_ / "samples.csv").string(); }

 private:
  std::filesystem::path dir_;
  std::FILE* file_ = nullptr;
  std::optional<std::uintmax_t> whole_;  // the whole rows' length, to cut to before appending
};

}  // namespace chaintune::workflow
