#pragma once
// The processes of one run. Built with MPI (cmake -DORTHOPD_MPI=ON), a run started by
// mpirun spreads over its ranks (decomposition.hpp); without MPI, or started on its own,
// it is one rank and none of these calls communicates.
//
// No operation rounds a double on the way: values move unchanged, and sums of doubles are
// exact sums (exact_sum.hpp) whose integers add, so a run gives the same bits on any number
// of ranks as on one process.

#include <cstdint>
#include <initializer_list>
#include <vector>

#include "orthopd/discretization/decomposition.hpp"
#include "orthopd/support/exact_sum.hpp"

namespace orthopd {

class Communicator {
 public:
  // This process's (MPI_COMM_WORLD once an MpiSession exists, else one rank).
  static const Communicator& world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // Sums of integers over the ranks, in place.
  void sum(std::int64_t* values, int count) const;
  // Exact sums over the ranks, in place: every rank gets the sum of all ranks' values.
  void sum(ExactSum* sums, int count) const;
  bool any(bool value) const;
  int max(int value) const;
  std::int64_t min(std::int64_t value) const;
  // The largest of each byte over the ranks, on the root (the others' are left as they are).
  void max_to_root(std::vector<std::uint8_t>& bytes) const;
  // Every rank's values, one after the other in rank order, to every rank.
  std::vector<std::int64_t> gather_all(const std::vector<std::int64_t>& mine) const;

  // Every step: the send points' values of each array to each peer, into its ghosts.
  void exchange(const Decomposition& d, std::initializer_list<double*> arrays) const;
  // The exchange run backwards, for flags (0 or 1) of reached points: each ghost's flag to
  // its owner, where a point not yet flagged that a peer flagged becomes 2.
  void return_to_owners(const Decomposition& d, std::uint8_t* flags) const;
  // Each rank's own points of a per-point array to every rank.
  void gather_points(const Decomposition& d, double* values) const;
  // Each rank's own tiles of a per-(tile, k) byte array (Bonds::intact) to every rank.
  void gather_tiles(const Decomposition& d, std::uint8_t* bytes, std::size_t per_tile) const;

 private:
  friend class MpiSession;
  int rank_ = 0, size_ = 1;
  mutable std::vector<std::vector<double>> send_, recv_;  // per peer, reused every step
};

// MPI_Init and MPI_Finalize around main (a no-op without MPI). After an error on one rank
// that the others cannot know of, abort() ends every rank.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[noreturn]] static void abort(int code);
};

// True in a build with MPI (the option ORTHOPD_MPI).
bool built_with_mpi();

}  // namespace orthopd
