#pragma once
// Which bonds a pre-existing crack cuts (docs/model.md section 8).
//
// The rule, decided without round-off ambiguity (tolerance 1e-9 dx):
// - a point belongs to the crack's left face (left of a -> b) when its signed distance
//   from the crack line is >= -tol, so a point lying on the crack is on the left face;
// - a bond is cut when its end points are on different faces and it meets the crack
//   line inside the closed segment [a, b] (a bond through a crack tip is cut);
// - a bond that lies along the crack line is not cut (both ends on the left face).
// So a crack through lattice points separates the points on it from the right face.

#include "orthopd/scene/scene.hpp"

namespace orthopd {

// A crack's line, formed once so that testing many bonds against it does not recompute
// it: the same operations as crack_cuts, so the same bits.
struct CrackLine {
  Vec2 a{0, 0};
  double tx = 0, ty = 0, len = 0;  // b - a and its length

  explicit CrackLine(const Crack& crack);
  // Signed distance of r from the line, > 0 on the left face (NaN for a zero-length crack,
  // which therefore cuts nothing).
  double side(const Vec2& r) const { return (tx * (r[1] - a[1]) - ty * (r[0] - a[0])) / len; }
  bool cuts(const Vec2& p, const Vec2& q, double tol) const;
};

bool crack_cuts(const Crack& crack, const Vec2& p, const Vec2& q, double tol);

// Distance from point p to the segment [a, b].
double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b);

}  // namespace orthopd
