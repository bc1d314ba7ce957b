#include "chaintune/io/outputs.h"
#include "chaintune/io/words.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <thread>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"
#include "chaintune/sim/lanes.h"
#include "results_json.h"

namespace chaintune::io {

namespace {
// FNV-1a, 64 bits: a stable name for a path.
std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}
}  // namespace

namespace fs = std::filesystem;

std::string real_path(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p.empty() ? fs::path(".") : fs::path(p), ec).lexically_normal();
  fs::path c = fs::weakly_canonical(a, ec);  // a symlink loop leaves ec set: keep the lexical form
  fs::path r = ec ? a : c.lexically_normal();
  while (r.has_relative_path() && r.filename().empty()) r = r.parent_path();  // "out/" is out
  return r.string();
}

bool is_within(const std::string& inner, const std::string& outer) {
  const fs::path in(real_path(inner)), out(real_path(outer));
  auto i = in.begin();
  for (auto o = out.begin(); o != out.end(); ++o, ++i)
    if (i == in.end() || *i != *o) return false;
  return true;
}

namespace {

// The nearest existing ancestor folder of `p` (p itself excluded).
fs::path existing_ancestor(const fs::path& p) {
  std::error_code ec;
  for (fs::path up = p.parent_path(); !up.empty(); up = up.parent_path()) {
    if (fs::is_directory(up, ec)) return up;
    if (up == up.parent_path()) break;
  }
  return fs::path("/");
}

}  // namespace

FolderLock::FolderLock(const std::string& dir) {
  // One key per folder however it is written: its real path.
  const std::string key = real_path(dir);
  char name[48];
  std::snprintf(name, sizeof name, ".chaintune-lock-%016llx", static_cast<unsigned long long>(fnv1a(key)));
  const fs::path file = existing_ancestor(fs::path(key)) / name;
  // Open, lock, and check that the lock file is still the one at that path: a run that ends
  // removes its file, so one that opened it just before must lock a new one.
  for (int attempt = 0; attempt < 8; ++attempt) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) return;  // no lock to be had in a read-only parent: the write will say why
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw InputError({dir, 0, "--out"}, "a folder no other chaintune run is writing into",
                       "one that another run is writing into now");
    }
    struct stat held {}, there {};
    if (::fstat(fd_, &held) == 0 && ::stat(file.c_str(), &there) == 0 && held.st_ino == there.st_ino &&
        held.st_dev == there.st_dev) {
      file_ = file.string();
      return;
    }
    ::close(fd_);  // removed by the run that held it: take the new one
    fd_ = -1;
  }
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  if (!file_.empty()) ::unlink(file_.c_str());  // while still held: no one can hold this inode after
  ::close(fd_);                                 // releases the flock
}

void OutputSet::check(const std::string& dir, bool force, const std::vector<std::string>& inputs) {
  if (dir.empty()) throw InputError("--out: expected a folder path, got an empty string");
  for (const std::string& in : inputs)
    if (!in.empty() && is_within(in, dir))
      throw InputError({dir, 0, "--out"}, "a folder that holds none of the run's inputs (its outputs would replace them)",
                       "one that holds '" + in + "'");
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    // The folder will be created: its nearest existing ancestor must be a folder.
    for (fs::path up = fs::absolute(fs::path(dir)).lexically_normal().parent_path(); !up.empty();
         up = up.parent_path()) {
      if (!fs::exists(up, ec)) {
        if (up == up.parent_path()) break;
        continue;
      }
      if (!fs::is_directory(up, ec))
        throw InputError({dir, 0, "--out"}, "a folder that can be created", "'" + up.string() + "' is a file");
      break;
    }
    return;
  }
  if (!fs::is_directory(dir, ec))
    throw InputError({dir, 0, "--out"}, "a folder", "an existing file");
  if (!force && !fs::is_empty(dir, ec))
    throw InputError({dir, 0, "--out"}, "a new or empty folder (or --force)",
                     "a folder that is not empty");
}

void OutputSet::check_replaceable(const std::string& dir) {
  const std::string out = real_path(dir);
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (dir.empty() || fs::path(out) == fs::path(out).root_path() || (!ec && is_within(cwd.string(), out)))
    throw InputError({dir, 0, "--out"}, "a folder of its own (it is replaced whole), not the working directory or one that holds it",
                     "'" + dir + "'");
}

namespace {

// <parent>/.<name>.partial-<pid>-<thread>-<n>: unique per process, thread and object.
fs::path staging_folder(const fs::path& dir) {
  static std::atomic<unsigned long> counter{0};
  const auto thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  const fs::path name = dir.filename().empty() ? dir.parent_path().filename() : dir.filename();
  const fs::path parent = fs::absolute(dir).parent_path();
  std::string suffix = ".partial-" + std::to_string(::getpid());
  suffix.append("-").append(std::to_string(thread % 1000000007UL));
  suffix.append("-").append(std::to_string(counter++));
  // Within NAME_MAX (255 bytes) for any legal folder name: a long one is cut, and its hash
  // keeps two cut names apart.
  std::string stem = name.string();
  constexpr std::size_t kNameMax = 255;
  if (1 + stem.size() + suffix.size() > kNameMax) {
    char h[24];
    std::snprintf(h, sizeof h, "-%016llx", static_cast<unsigned long long>(fnv1a(stem)));
    stem = stem.substr(0, kNameMax - 1 - suffix.size() - std::strlen(h)) + h;
  }
  return parent / ("." + stem + suffix);
}

}  // namespace

OutputSet::OutputSet(std::string dir) : dir_(std::move(dir)) {
  fs::path d = fs::absolute(fs::path(dir_)).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "out/" names the folder out
  dir_ = d.string();
  std::error_code ec;
  fs::create_directories(d.parent_path(), ec);
  if (ec) throw std::runtime_error(d.parent_path().string() + ": cannot create the folder: " + ec.message());
  staging_ = staging_folder(d).string();
  fs::create_directory(staging_, ec);
  if (ec) throw std::runtime_error(staging_ + ": cannot create a temporary folder: " + ec.message());
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);  // nothing when committed whole
}

std::string OutputSet::staging_path(const std::string& name) const {
  return (fs::path(staging_) / name).string();
}

void OutputSet::add(const std::string& name) {
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void OutputSet::write(const std::string& name, const std::string& content) {
  const fs::path p = staging_path(name);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);  // names may hold a folder: worst/1.toml
  BufferedFile f(p.string());
  f.buffer() = content;
  f.close();
  add(name);
}

void OutputSet::commit(const std::vector<std::string>& replaces) {
  std::error_code ec;
  if (!fs::exists(dir_, ec)) {
    fs::rename(staging_, dir_, ec);
    if (ec) throw std::runtime_error(dir_ + ": cannot move the outputs into place: " + ec.message());
    staging_.clear();
    committed_ = true;
    return;
  }
  // Old outputs go first, so that no old file sits beside new ones.
  for (const auto& name : replaces) fs::remove_all(fs::path(dir_) / name, ec);
  for (const auto& name : files_) fs::remove(fs::path(dir_) / name, ec);
  for (const auto& name : files_) {
    fs::create_directories((fs::path(dir_) / name).parent_path(), ec);
    fs::rename(fs::path(staging_) / name, fs::path(dir_) / name, ec);
    if (ec) throw std::runtime_error((fs::path(dir_) / name).string() + ": cannot move into place: " + ec.message());
  }
  committed_ = true;
}

// Flush threshold of BufferedFile.
constexpr std::size_t kFlushBytes = 1 << 20;

BufferedFile::BufferedFile(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  buffer_.reserve(kFlushBytes + 4096);
}

BufferedFile::~BufferedFile() {
  if (file_ != nullptr) std::fclose(file_);
}

void BufferedFile::flush() {
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    failed_ = true;
  buffer_.clear();
}

void BufferedFile::written() {
  if (buffer_.size() >= kFlushBytes) flush();
}

void BufferedFile::close() {
  flush();
  if (std::fflush(file_) != 0) failed_ = true;
  const int err = errno;
  if (std::fclose(file_) != 0) failed_ = true;
  file_ = nullptr;
  if (failed_) throw std::runtime_error(path_ + ": write failed: " + std::strerror(err));
}

namespace {


}  // namespace

std::string summary_json_text(const sim::Study& study, const sim::RunSummary& run,
                              const std::vector<std::string>& warnings) {
  return summary_json(study, run, warnings).dump(2) + "\n";
}

nlohmann::json summary_json(const sim::Study& study, const sim::RunSummary& run, const std::vector<std::string>& warnings) {
  nlohmann::json j;
  j["settling_time"] = {{"subsystem1", detail::number_json(run.sub[0].settling_time)},
                        {"subsystem2", detail::number_json(run.sub[1].settling_time)},
                        {"overall", detail::number_json(run.overall_settling_time)},
                        {"tolerance", run.tolerance},
                        {"dwell", study.metrics.dwell(study.simulation.horizon)}};
  j["settled"] = run.settled;
  j["peak_torque"] = {run.sub[0].peak_torque, run.sub[1].peak_torque};
  j["diverged"] = run.diverged;
  j["diverged_at"] = detail::number_json(run.diverged_at);
  j["t_end"] = run.t_end;
  j["samples"] = run.samples;
  j["engine"] = sim::engine_label(run);
  nlohmann::json subs = nlohmann::json::array();
  for (std::size_t i = 0; i < 2; ++i) {
    const sim::SubsystemMetrics& m = run.sub[i];
    subs.push_back({{"subsystem", i + 1},
                    {"settling_time", detail::number_json(m.settling_time)},
                    {"not_settled", m.not_settled == sim::NotSettled::kNone ? nlohmann::json(nullptr)
                                                                            : nlohmann::json(sim::describe(m.not_settled))},
                    {"entered_too_late", detail::number_json(m.unconfirmed_entry)},
                    {"reaching_time", detail::number_json(m.reaching_time)},
                    {"sliding_band", m.sliding_band},
                    {"eps0", m.eps0},
                    {"reaching_margin", m.reaching_margin},
                    {"residual_band", m.residual_band},
                    {"itae", m.itae},
                    {"peak_torque", m.peak_torque},
                    {"energy", m.energy},
                    {"torque_variation", m.torque_variation},
                    {"max_abs_tau_r", m.max_abs_tau_r},
                    {"b_max_abs_tau_r", detail::number_json(m.switching ? std::optional<double>(m.switching->b * m.max_abs_tau_r) : std::nullopt)},
                    {"a_b", detail::number_json(m.switching ? std::optional<double>(m.switching->a_b) : std::nullopt)},
                    {"saturated_fraction", m.saturated_fraction}});
  }
  j["subsystems"] = subs;
  j["warnings"] = warnings;
  return j;
}

std::string_view trajectory_csv_header() {
  return "t,e1,ut1,e2,xt3,ut2,tau1,tau2,tau1r,tau2r,eps1,eps2,x1,x2,x3,u1,u2,x1r,x2r,"
         "tau1h,tau2h,tau1_cmd,tau2_cmd,eps1_hat,eps2_hat,d1,d2,f1,f2,x,y,theta,v,w\n";
}

std::array<double, kTrajectoryColumns> trajectory_values(const sim::TrajectoryRow& r) {
  const model::UnicycleState q = model::unicycle_from_chained(r.x);
  return {r.t,        r.z.e1,    r.z.ut1,   r.z.e2,    r.z.xt3,   r.z.ut2,   r.tau1,   r.tau2,   r.u.tau1r,
          r.u.tau2r,  r.eps1,    r.eps2,    r.x.x1(),  r.x.x2(),  r.x.x3(),  r.x.u1(), r.x.u2(), r.ref.x1r,
          r.ref.x2r,  r.u.tau1h, r.u.tau2h, r.u.tau1,  r.u.tau2,  r.u.eps1,  r.u.eps2, r.d1,     r.d2,
          r.ref.f1,   r.ref.f2,  q.x,       q.y,       q.theta,   q.v,       q.w};
}

void append_trajectory_row(std::string& out, const sim::TrajectoryRow& r) {
  char buf[40];
  const std::array<double, kTrajectoryColumns> values = trajectory_values(r);
  for (std::size_t j = 0; j < values.size(); ++j) {
    const auto res = std::to_chars(buf, buf + sizeof buf - 1, values[j]);  // shortest round trip
    *res.ptr = j + 1 < values.size() ? ',' : '\n';
    out.append(buf, static_cast<std::size_t>(res.ptr - buf + 1));
  }
}

std::string trajectory_csv(const sim::TrajectoryLog& log) {
  std::string out(trajectory_csv_header());
  out.reserve(out.size() + log.rows.size() * 420);
  for (const sim::TrajectoryRow& r : log.rows) append_trajectory_row(out, r);
  return out;
}

std::string summary_text(const sim::Study& study, const sim::RunSummary& run, const std::vector<std::string>& warnings) {
  const auto time = [](const std::optional<double>& t) { return settling_words(t); };
  std::ostringstream s;
  s << "tolerance " << format_number(run.tolerance) << " on |z|_inf, horizon "
    << format_number(study.simulation.horizon) << " s, control period "
    << format_number(study.simulation.control_period) << " s\n";
  if (run.diverged) s << "DIVERGED at t = " << format_number(*run.diverged_at) << " s\n";
  // Not settled, with the reason: outside the band at the horizon, or entered too late to
  // confirm (the dwell rule).
  auto sub = [&time](const sim::SubsystemMetrics& m) {
    if (m.not_settled == sim::NotSettled::kEnteredTooLate && m.unconfirmed_entry) {
      char b[96];
      std::snprintf(b, sizeof b, "not settled (entered at %.3f s, too late to confirm)", *m.unconfirmed_entry);
      return std::string(b);
    }
    if (m.not_settled == sim::NotSettled::kOutsideAtHorizon) return std::string("not settled (outside the band at the horizon)");
    return time(m.settling_time);
  };
  s << "settling time: subsystem 1 " << sub(run.sub[0]) << ", subsystem 2 " << sub(run.sub[1]) << ", overall "
    << time(run.overall_settling_time) << "\n";
  char b[200];
  std::snprintf(b, sizeof b, "peak |tau|: %.4g, %.4g   residual band: %.3g, %.3g\n",
                run.sub[0].peak_torque, run.sub[1].peak_torque, run.sub[0].residual_band,
                run.sub[1].residual_band);
  s << b;
  for (const auto& w : warnings) s << "warning: " << w << "\n";
  return s.str();
}

}  // namespace chaintune::io
