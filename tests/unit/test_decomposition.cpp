// The split of a plate over MPI ranks (decomposition.hpp): every tile owned once, in
// ranges of about equal bonds, and every bond that crosses ranks known at both ends.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "orthopd/discretization/decomposition.hpp"
#include "orthopd/model/model.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

Model plate(PointOrder order) {
  Scene s = scenes::elastic_plate(20e-3, 16e-3, 0.5e-3);
  s.holes.push_back({{4e-3, 3e-3}, 2.2e-3});
  s.cracks.push_back({{-6e-3, -4e-3}, {-1e-3, -2e-3}});
  return build_model(s, order, Isa::scalar);
}

std::size_t bonds_of(const Bonds& b, std::size_t begin, std::size_t end) {
  std::size_t n = 0;
  for (std::size_t i = begin; i < end; ++i) b.for_each_bond(i, [&](std::size_t, std::int32_t) { ++n; });
  return n;
}

TEST(Decomposition, OneRankOwnsEverythingAndSendsNothing) {
  const Model m = plate(PointOrder::column_strips);
  const Decomposition d = decompose(m.bonds, 1, 0);
  EXPECT_FALSE(d.distributed());
  EXPECT_EQ(d.point_begin, 0u);
  EXPECT_EQ(d.point_end, m.bonds.points);
  EXPECT_EQ(d.tiles.end, m.bonds.tiles);
  EXPECT_TRUE(d.peers.empty());
  EXPECT_EQ(d.ghosts(), 0u);
}

TEST(Decomposition, OwnsEveryTileOnceAndKnowsBothEndsOfEveryBond) {
  for (const PointOrder order : {PointOrder::column_strips, PointOrder::morton}) {
    const Model m = plate(order);
    for (const int ranks : {2, 3, 4, 7}) {
      SCOPED_TRACE(std::to_string(ranks) + " ranks, " + (order == PointOrder::morton ? "Morton" : "strips"));
      std::vector<Decomposition> all;
      for (int r = 0; r < ranks; ++r) all.push_back(decompose(m.bonds, ranks, r));
      std::size_t next = 0;
      const std::size_t total = bonds_of(m.bonds, 0, m.bonds.points);
      for (const Decomposition& d : all) {
        EXPECT_EQ(d.first_tile, all[0].first_tile);  // every rank sees the same split
        EXPECT_EQ(d.tiles.begin, next);
        next = d.tiles.end;
        // About equal work: within a few tiles' bonds of an equal share.
        const double share = double(bonds_of(m.bonds, d.point_begin, d.point_end)) / double(total);
        EXPECT_NEAR(share, 1.0 / ranks, 0.02);
        // Every bond of an own point ends at an own point or at a ghost of its owner.
        for (std::size_t i = d.point_begin; i < d.point_end; ++i) {
          m.bonds.for_each_bond(i, [&](std::size_t, std::int32_t j) {
            if (std::size_t(j) >= d.point_begin && std::size_t(j) < d.point_end) return;
            const int owner = d.owner(std::size_t(j));
            const auto peer =
                std::find_if(d.peers.begin(), d.peers.end(), [&](const auto& p) { return p.rank == owner; });
            ASSERT_NE(peer, d.peers.end()) << "point " << j;
            EXPECT_TRUE(std::binary_search(peer->recv.begin(), peer->recv.end(), j)) << j;
            EXPECT_TRUE(std::binary_search(peer->send.begin(), peer->send.end(), std::int32_t(i))) << i;
          });
        }
        // What a rank receives from a peer is what that peer sends it.
        for (const Decomposition::Peer& p : d.peers) {
          const auto& back = all[std::size_t(p.rank)].peers;
          const auto mirror = std::find_if(back.begin(), back.end(), [&](const auto& q) { return q.rank == d.rank; });
          ASSERT_NE(mirror, back.end());
          EXPECT_EQ(mirror->send, p.recv);
          EXPECT_EQ(mirror->recv, p.send);
          for (std::int32_t j : p.recv) EXPECT_EQ(d.owner(std::size_t(j)), p.rank);
        }
      }
      EXPECT_EQ(next, m.bonds.tiles);
    }
  }
}

}  // namespace
