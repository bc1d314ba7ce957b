#pragma once
// What a workflow needs from whoever drives it (the CLI, a test, the Python bindings): where
// progress and messages go, when to stop, what draws figures, and, across processes, how the ranks exchange rows.
// Every hook may be left empty: then the workflow is silent and runs to the end.

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "chaintune/core/error.h"

namespace chaintune::workflow {

class FigureRenderer;  // chaintune/workflow/figure.h

struct Hooks {
  // Progress of the work labelled `label` ("montecarlo"): `what` says how far it is, `fraction`
  // in [0, 1] (0 when unknown); the first call, with an empty `what`, says the work started.
  // progress_done(label) ends that work's progress.
  std::function<void(const std::string& label, const std::string& what, double fraction)> progress;
  std::function<void(const std::string& label)> progress_done;
  // Polled at every progress check; true stops the work (the stop of Ctrl-C).
  std::function<bool()> stop;
  // Where a result for the user goes (the CLI's stdout), and a note about the work (its stderr).
  std::function<void(const std::string& text)> on_result;
  std::function<void(const std::string& line)> on_note;
  // What draws the figures (no_renderer(): none); null is gnuplot when it is installed.
  const FigureRenderer* figures = nullptr;

  [[nodiscard]] bool stopped() const { return stop && stop(); }
  void result(const std::string& text) const {
    if (on_result) on_result(text);
  }
  void note(const std::string& line) const {
    if (on_note) on_note(line);
  }
};

// One piece of work's progress through the hooks; `quiet` (or no hook) shows nothing.
class Progress {
 public:
  Progress(const Hooks& hooks, std::string label, bool quiet)
      : hooks_(hooks), label_(std::move(label)), on_(!quiet && hooks.progress) {
    if (on_) hooks_.progress(label_, "", 0.0);
  }
  ~Progress() { done(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void update(const std::string& what, double fraction) {
    if (on_) hooks_.progress(label_, what, fraction);
  }
  void done() {
    if (on_ && hooks_.progress_done) hooks_.progress_done(label_);
    on_ = false;
  }

 private:
  const Hooks& hooks_;
  std::string label_;
  bool on_;
};

// Thrown by a workflow that stopped because Hooks::stop said so; nothing of it is written
// (a Monte Carlo run keeps its checkpoint instead). The CLI maps it to exit code 130.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};
constexpr int kExitInterrupted = 130;

// A Monte Carlo sample that the loader or the stated bounds refuse, found while the samples
// run: on one MPI rank only (the others never draw it), so that rank reports it.
struct SampleRefused : InputError {
  explicit SampleRefused(const InputError& e) : InputError(e) {}
};

// The processes of a Monte Carlo run: one (the default), or the ranks of an MPI job, which the
// app injects. Rank 0 writes every output.
class Gatherer {
 public:
  virtual ~Gatherer() = default;
  [[nodiscard]] virtual int rank() const { return 0; }
  [[nodiscard]] virtual int size() const { return 1; }
  // Rank 0's value to every rank.
  [[nodiscard]] virtual long broadcast(long value) const { return value; }
  // Every rank's text, in rank order, on rank 0 (the others get an empty list).
  [[nodiscard]] virtual std::vector<std::string> gather(const std::string& text) const { return {text}; }
  // Every rank's text, in rank order, on every rank.
  [[nodiscard]] virtual std::vector<std::string> all_gather(const std::string& text) const { return {text}; }
};

}  // namespace chaintune::workflow
