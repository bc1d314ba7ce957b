#include "mpi_world.h"

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "chaintune/core/error.h"

#ifdef CHAINTUNE_WITH_MPI
#include <mpi.h>
#endif

namespace chaintune::app {

MpiWorld::MpiWorld() {
#ifdef CHAINTUNE_WITH_MPI
  // Only under a launcher: a plain run stays a single process without touching MPI.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMI_SIZE") == nullptr) return;
  int already = 0;
  MPI_Initialized(&already);
  if (!already) {
    MPI_Init(nullptr, nullptr);
    initialised_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#endif
}

MpiWorld::~MpiWorld() {
#ifdef CHAINTUNE_WITH_MPI
  if (initialised_) MPI_Finalize();
#endif
}

long MpiWorld::broadcast(long value) const {
#ifdef CHAINTUNE_WITH_MPI
  if (size_ > 1) MPI_Bcast(&value, 1, MPI_LONG, 0, MPI_COMM_WORLD);
#endif
  return value;
}

#ifdef CHAINTUNE_WITH_MPI
namespace {
// Where each rank's text starts in the gathered whole, and the whole's length.
std::vector<int> offsets_of(const std::vector<int>& lengths, int& total) {
  std::vector<int> offsets(lengths.size(), 0);
  total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = total;
    total += lengths[r];
  }
  return offsets;
}
// The rank texts of a gathered whole.
std::vector<std::string> split(const std::string& all, const std::vector<int>& offsets, const std::vector<int>& lengths) {
  std::vector<std::string> out;
  for (std::size_t r = 0; r < lengths.size(); ++r)
    out.push_back(all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
  return out;
}
}  // namespace
#endif

std::vector<std::string> MpiWorld::gather(const std::string& text) const {
  if (size_ == 1) return {text};
#ifdef CHAINTUNE_WITH_MPI
  int length = static_cast<int>(text.size());
  std::vector<int> lengths(static_cast<std::size_t>(size_));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  const std::vector<int> offsets = offsets_of(lengths, total);
  std::string all(rank_ == 0 ? static_cast<std::size_t>(total) : 0, '\0');
  MPI_Gatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  return rank_ == 0 ? split(all, offsets, lengths) : std::vector<std::string>{};
#else
  return {text};
#endif
}

std::vector<std::string> MpiWorld::all_gather(const std::string& text) const {
  if (size_ == 1) return {text};
#ifdef CHAINTUNE_WITH_MPI
  int length = static_cast<int>(text.size());
  std::vector<int> lengths(static_cast<std::size_t>(size_));
  MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  const std::vector<int> offsets = offsets_of(lengths, total);
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);
  return split(all, offsets, lengths);
#else
  return {text};
#endif
}

void MpiWorld::abort(int code) const {
#ifdef CHAINTUNE_WITH_MPI
  if (size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

int MpiWorld::run(const std::function<int()>& command) const {
  if (size_ == 1) return command();
  // Across processes a failure on one rank must end them all. A Monte Carlo sample refused on
  // one rank (only it draws that sample) is that rank's usual line on stderr; any other bad
  // input is found alike by every rank, and rank 0 says it.
  try {
    return command();
  } catch (const workflow::SampleRefused& e) {
    std::fprintf(stderr, "chaintune: %s\n", e.what());
    std::fflush(stderr);
    abort(2);
  } catch (const InputError& e) {
    if (rank_ == 0) std::fprintf(stderr, "chaintune: %s\n", e.what());
    std::fflush(stderr);
    abort(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chaintune: error (rank %d): %s\n", rank_, e.what());
    abort(1);
  }
}

bool MpiWorld::built_with_mpi() {
#ifdef CHAINTUNE_WITH_MPI
  return true;
#else
  return false;
#endif
}

}  // namespace chaintune::app
