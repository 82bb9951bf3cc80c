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

#include "orthopd/scene.hpp"

namespace orthopd {

bool crack_cuts(const Crack& crack, const Vec2& p, const Vec2& q, double tol);

// Distance from point p to the segment [a, b].
double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b);

}  // namespace orthopd
