#pragma once
// The processes of an `mpirun -np R chaintune montecarlo ...` (Debian's OpenMPI, optional at
// build time): rank, size, and the two collectives the Monte Carlo command needs. Without MPI
// (or outside mpirun) it is one process, rank 0 of 1, and every call is trivial.

#include <functional>
#include <string>
#include <vector>

#include "chaintune/workflow/hooks.h"

namespace chaintune::app {

class MpiWorld final : public workflow::Gatherer {
 public:
  MpiWorld();   // initialises MPI when built with it and started by mpirun
  ~MpiWorld() override;  // finalises what it initialised
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;
  [[nodiscard]] int rank() const override { return rank_; }
  [[nodiscard]] int size() const override { return size_; }
  // Rank 0's value to every rank.
  [[nodiscard]] long broadcast(long value) const override;
  // Every rank's text, in rank order, on rank 0 (others get an empty list).
  [[nodiscard]] std::vector<std::string> gather(const std::string& text) const override;
  // Every rank's text, in rank order, on every rank.
  [[nodiscard]] std::vector<std::string> all_gather(const std::string& text) const override;
  [[nodiscard]] static bool built_with_mpi();
  // Runs a command on this rank: its exit code, or, across processes, a failure ends every rank
  // (exit 2 for bad input, said once, 1 otherwise).
  [[nodiscard]] int run(const std::function<int()>& command) const;
  // Ends every process of the run (a failure on one rank would leave the others waiting).
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
  bool initialised_ = false;
};

}  // namespace chaintune::app
