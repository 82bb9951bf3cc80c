#pragma once
// Domain decomposition for runs on several processes (communicator.hpp): each rank owns a
// contiguous range of tiles of the storage order (column strips by default, lattice.hpp)
// and keeps, besides its own points, ghost copies of the points its bonds reach in other
// ranks' ranges (one horizon deep). Every rank holds the whole model; a rank computes the
// forces, bonds and motion of its own points only, and receives its ghosts' displacements
// every step.
//
// Pure bookkeeping, with no communication: the same function on every rank gives every
// rank the same view of who owns what and who sends what to whom.

#include <cstdint>
#include <vector>

#include "orthopd/discretization/bonds.hpp"

namespace orthopd {

// Tiles [begin, end) of Bonds (8 points each; the last may be partial).
struct TileRange {
  std::size_t begin = 0, end = 0;
};

struct Decomposition {
  int ranks = 1, rank = 0;
  std::vector<std::size_t> first_tile;   // rank r owns tiles [first_tile[r], first_tile[r + 1])
  std::vector<std::size_t> first_point;  // and stored points [first_point[r], first_point[r + 1])
  TileRange tiles;                       // this rank's
  std::size_t point_begin = 0, point_end = 0;

  // Points exchanged with one other rank every step, sorted by stored index.
  struct Peer {
    int rank = 0;
    std::vector<std::int32_t> send;  // this rank's points that the peer's bonds reach
    std::vector<std::int32_t> recv;  // the peer's points that this rank's bonds reach (ghosts)
  };
  std::vector<Peer> peers;  // by rank

  bool distributed() const { return ranks > 1; }
  bool owns(std::size_t point) const { return point >= point_begin && point < point_end; }
  int owner(std::size_t point) const;
  std::size_t ghosts() const;  // points received every step
};

// Splits the tiles into `ranks` ranges of nearly equal bond slots (ties and holes make
// the counts differ by at most a tile's worth), and lists each rank's ghosts and the
// points it sends.
Decomposition decompose(const Bonds& bonds, int ranks, int rank);

}  // namespace orthopd
