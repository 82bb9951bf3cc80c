#pragma once
// Whether a walk over bonds from a seed point reaches a target point, stepping only onto
// points that pass a test (docs/model.md section 13: t_edge and t_fail), on a plate split
// over MPI ranks without gathering a per-point array (docs/model.md section 20).
//
// Each rank walks depth first over its own points from its seeds, and marks the ghosts it
// steps onto. After at most an eighth of its points (or when it has nowhere left to go) it
// stops for a round: the ranks tell each ghost's owner that it was reached (the halo
// exchange run backwards), and the owners walk on from those points in the next round. This
// repeats until a rank reaches a target or no rank has anywhere left to go. Each round costs
// a byte per ghost and two one-value reductions; the rounds let a walk that dives across the
// ranks end as soon as it arrives, as one process's does, instead of each rank first
// exhausting its part. The points reached are those one walk over the whole plate reaches,
// in whatever order, so the answer is the same on any number of ranks; on one process it is
// that walk, stopping at the first target it meets.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

// passes(i): the walk may step onto point i (asked for own points and ghosts); joins(i, k, j):
// the bond in slot k of own point i, to j, may be walked; seed(i), target(i): of own points.
template <class Passes, class Joins, class Seed, class Target>
bool walk_reaches(const Model& m, Passes&& passes, Joins&& joins, Seed&& seed, Target&& target) {
  const Decomposition& d = m.domain;
  const Communicator& world = Communicator::world();
  std::vector<std::uint8_t> seen(m.bonds.points, 0);
  std::vector<std::int32_t> stack;
  for (std::size_t i = d.point_begin; i < d.point_end; ++i) {
    if (seed(i) && passes(i)) {
      seen[i] = 1;
      stack.push_back(std::int32_t(i));
    }
  }
  // Pops per round: an eighth of the rank's points, and at least enough for a walk across
  // a small part.
  const std::size_t budget = d.distributed() ? (d.point_end - d.point_begin) / 8 + 1024 : SIZE_MAX;
  while (true) {
    bool found = false;
    for (std::size_t pops = 0; pops < budget && !stack.empty() && !found; ++pops) {
      const std::int32_t i = stack.back();
      stack.pop_back();
      found = target(std::size_t(i));
      m.bonds.for_each_bond(std::size_t(i), [&](std::size_t k, std::int32_t j) {
        if (seen[std::size_t(j)] || !passes(std::size_t(j)) || !joins(std::size_t(i), k, j)) return;
        seen[std::size_t(j)] = 1;
        if (d.owns(std::size_t(j))) stack.push_back(j);  // a ghost is its owner's to walk on from
      });
    }
    if (!d.distributed()) return found;
    if (world.any(found)) return true;
    // The ghosts reached to their owners, which walk on from the points new to them
    // (marked 2 until they are on the stack).
    world.return_to_owners(d, seen.data());
    for (const Decomposition::Peer& peer : d.peers) {
      for (const std::int32_t p : peer.send) {
        if (seen[std::size_t(p)] != 2) continue;
        seen[std::size_t(p)] = 1;
        stack.push_back(p);
      }
    }
    if (!world.any(!stack.empty())) return false;
  }
}

}  // namespace orthopd
