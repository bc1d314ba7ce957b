#include "checkpoint.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace chaintune::workflow {

namespace fs = std::filesystem;

namespace {
std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// Up to the last whole row.
void whole_rows(std::string& text) { text.resize(text.rfind('\n') + 1); }
}  // namespace

void MemoryCheckpoint::start(const std::string& fingerprint, const std::string& header) {
  fingerprint_ = fingerprint;
  rows_ = header;
}
std::string MemoryCheckpoint::rows() {
  whole_rows(rows_);
  return rows_;
}
void MemoryCheckpoint::discard() {
  fingerprint_.reset();
  rows_.clear();
}

FolderCheckpoint::FolderCheckpoint(const fs::path& out) : dir_(out / ".montecarlo.partial") {}

void FolderCheckpoint::start(const std::string& fingerprint, const std::string& header) {
  close();
  std::error_code ec;
  fs::remove_all(dir_, ec);
  fs::create_directories(dir_);
  std::ofstream(dir_ / "fingerprint", std::ios::binary) << fingerprint;
  std::ofstream(dir_ / "samples.csv", std::ios::binary) << header;
}

std::optional<std::string> FolderCheckpoint::fingerprint() const {
  if (!fs::exists(dir_ / "fingerprint")) return std::nullopt;
  return read_all(dir_ / "fingerprint");
}

std::string FolderCheckpoint::rows() {
  close();
  std::string text = read_all(dir_ / "samples.csv");
  whole_rows(text);
  whole_ = text.size();
  return text;
}

void FolderCheckpoint::append(const std::string& rows) {
  if (file_ == nullptr) {
    if (whole_) {  // a row cut by a kill goes before the first new row (the rows were checked)
      std::filesystem::resize_file(rows_path(), *whole_);
      whole_.reset();
    }
    file_ = std::fopen(rows_path().c_str(), "ab");
    if (file_ == nullptr) throw std::runtime_error(rows_path() + ": cannot append");
  }
  // Whole chunks: a kill leaves complete rows and at most one cut row.
  if (std::fwrite(rows.data(), 1, rows.size(), file_) != rows.size() || std::fflush(file_) != 0)
    throw std::runtime_error(rows_path() + ": write failed");
}

void FolderCheckpoint::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

void FolderCheckpoint::discard() {
  close();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

}  // namespace chaintune::workflow
