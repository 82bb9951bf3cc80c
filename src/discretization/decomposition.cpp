#include "orthopd/discretization/decomposition.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace orthopd {

int Decomposition::owner(std::size_t point) const {
  const auto it = std::upper_bound(first_point.begin(), first_point.end(), point);
  return int(it - first_point.begin()) - 1;
}

std::size_t Decomposition::ghosts() const {
  std::size_t n = 0;
  for (const Peer& p : peers) n += p.recv.size();
  return n;
}

Decomposition decompose(const Bonds& bonds, int ranks, int rank) {
  if (ranks < 1 || rank < 0 || rank >= ranks) throw std::invalid_argument("decompose: rank out of range");
  constexpr std::size_t T = Bonds::tile;
  Decomposition d;
  d.ranks = ranks;
  d.rank = rank;

  if (ranks == 1) {
    d.first_tile = {0, bonds.tiles};
    d.first_point = {0, bonds.points};
    d.tiles = {0, bonds.tiles};
    d.point_end = bonds.points;
    return d;
  }
  // Bonds per tile: a rank's work is its bonds (holes and edges leave tiles with fewer).
  std::vector<std::size_t> work(bonds.tiles + 1, 0);
  for (std::size_t t = 0; t < bonds.tiles; ++t) {
    std::size_t slots = 0;
    for (std::size_t i = t * T; i < std::min((t + 1) * T, bonds.points); ++i)
      bonds.for_each_bond(i, [&](std::size_t, std::int32_t) { ++slots; });
    work[t + 1] = work[t] + slots;
  }
  d.first_tile.assign(std::size_t(ranks) + 1, bonds.tiles);
  d.first_tile[0] = 0;
  for (int r = 1; r < ranks; ++r) {
    // The first tile at which the bonds so far reach r / ranks of all.
    const std::size_t goal = (work.back() * std::size_t(r) + std::size_t(ranks) / 2) / std::size_t(ranks);
    const std::size_t t = std::size_t(std::lower_bound(work.begin(), work.end(), goal) - work.begin());
    d.first_tile[std::size_t(r)] = std::clamp(t, d.first_tile[std::size_t(r) - 1], bonds.tiles);
  }
  d.first_point.resize(d.first_tile.size());
  for (std::size_t r = 0; r < d.first_tile.size(); ++r) d.first_point[r] = std::min(d.first_tile[r] * T, bonds.points);
  d.tiles = {d.first_tile[std::size_t(rank)], d.first_tile[std::size_t(rank) + 1]};
  d.point_begin = d.first_point[std::size_t(rank)];
  d.point_end = d.first_point[std::size_t(rank) + 1];

  // Bonds are stored from both ends, so the points this rank sends a peer are the ends
  // in this rank of the bonds that join them, and the ghosts the other ends.
  std::map<int, std::pair<std::set<std::int32_t>, std::set<std::int32_t>>> by_peer;
  for (std::size_t i = d.point_begin; i < d.point_end; ++i) {
    bonds.for_each_bond(i, [&](std::size_t, std::int32_t j) {
      if (d.owns(std::size_t(j))) return;
      auto& lists = by_peer[d.owner(std::size_t(j))];
      lists.first.insert(std::int32_t(i));
      lists.second.insert(j);
    });
  }
  for (auto& [peer, lists] : by_peer) {
    d.peers.push_back({peer, {lists.first.begin(), lists.first.end()}, {lists.second.begin(), lists.second.end()}});
  }
  return d;
}

}  // namespace orthopd
