#pragma once
// The cracks or holes near each part of the plate, so that cutting bonds and finding the
// points near a flaw test the few flaws close by instead of every flaw of the scene
// (docs/model-notes.md, "Crack cutting on a grid"; the rule is docs/model.md section 8).
//
// The lattice sites are grouped in square cells of m x m sites (in the lattice's frame when
// it is turned: the flaws are turned into it), m = ceil(reach / dx) + 1,
// and each cell lists, in increasing order, the flaws that come within reach + dx of it: a
// long crack is listed in the cells along it, not in every cell of its bounding box. The
// margin of one dx dwarfs any round-off of the geometry, so a flaw that comes within reach
// of a point is listed in the point's cell: testing the list gives the same answer, to the
// bit, as testing every flaw.

#include <cstdint>
#include <span>
#include <vector>

#include "orthopd/discretization/lattice.hpp"
#include "orthopd/scene/scene.hpp"

namespace orthopd {

class FlawGrid {
 public:
  // The cracks within reach of each cell. With cut_tol > 0, also every crack that can cut
  // a bond at most reach long from a point of the cell by crack_cuts' rule with that
  // tolerance: where a bond's end lies behind the crack line by less than the tolerance
  // (on the left face, yet behind the line), the bond's line meets the crack line outside
  // the bond, as far away as the bond is close to parallel to it, so such a crack is listed
  // around each lattice point within the tolerance behind its line, wherever its segment is.
  static FlawGrid of_cracks(const Scene& scene, const Lattice& lattice, double reach, double cut_tol = 0);
  // The holes whose disk comes within reach of each cell.
  static FlawGrid of_holes(const Scene& scene, const Lattice& lattice, double reach);

  // The flaws listed for the cell of lattice site (ix, iy), in increasing order.
  std::span<const std::int32_t> near(std::int32_t ix, std::int32_t iy) const {
    const std::size_t c = std::size_t(iy / m_) * std::size_t(ncx_) + std::size_t(ix / m_);
    return {ids_.data() + start_[c], ids_.data() + start_[c + 1]};
  }
  std::int32_t cell_sites() const { return m_; }  // m: sites along a cell's side
  std::size_t entries() const { return ids_.size(); }

 private:
  struct Entry {
    std::int64_t cell;
    std::int32_t flaw;
  };
  FlawGrid(const Lattice& lattice, double reach);
  void list_segment(std::int32_t flaw, const Vec2& a, const Vec2& b, std::vector<Entry>& out) const;
  void list_box(std::int32_t flaw, double x_lo, double x_hi, double y_lo, double y_hi, std::vector<Entry>& out) const;
  void list_far_cuts(std::int32_t flaw, const Crack& crack, const Lattice& lattice, double tol,
                     std::vector<Entry>& out) const;
  void fill(std::vector<Entry>& entries);

  double x0_ = 0, y0_ = 0;  // m, the lattice box's lower left corner in the lattice's frame
  double cell_ = 0;         // m, a cell's side: m dx
  double reach_ = 0;        // m, reach + dx
  std::int32_t m_ = 1, ncx_ = 0, ncy_ = 0;
  std::vector<std::int64_t> start_;  // per cell and one more: the cell's first entry in ids_
  std::vector<std::int32_t> ids_;
};

}  // namespace orthopd
