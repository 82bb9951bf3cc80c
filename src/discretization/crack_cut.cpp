#include "orthopd/discretization/crack_cut.hpp"

#include <algorithm>
#include <cmath>

namespace orthopd {

CrackLine::CrackLine(const Crack& crack)
    : a(crack.a), tx(crack.b[0] - crack.a[0]), ty(crack.b[1] - crack.a[1]), len(std::hypot(tx, ty)) {}

bool CrackLine::cuts(const Vec2& p_in, const Vec2& q_in, double tol) const {
  // The same answer for (p, q) and (q, p), to the last bit: a bond is cut from both ends.
  const bool swap = q_in < p_in;
  const Vec2& p = swap ? q_in : p_in;
  const Vec2& q = swap ? p_in : q_in;
  const double sp = side(p), sq = side(q);
  const bool p_left = sp >= -tol, q_left = sq >= -tol;
  if (p_left == q_left) return false;
  // Where the bond meets the crack line, as a fraction of the crack from a to b.
  const double lambda = sp / (sp - sq);
  const double cx = p[0] + lambda * (q[0] - p[0]), cy = p[1] + lambda * (q[1] - p[1]);
  const double along = ((cx - a[0]) * tx + (cy - a[1]) * ty) / len;
  return along >= -tol && along <= len + tol;
}

bool crack_cuts(const Crack& crack, const Vec2& p, const Vec2& q, double tol) {
  return CrackLine(crack).cuts(p, q, tol);
}

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double tx = b[0] - a[0], ty = b[1] - a[1];
  const double len2 = tx * tx + ty * ty;
  double t = len2 > 0 ? ((p[0] - a[0]) * tx + (p[1] - a[1]) * ty) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - (a[0] + t * tx), p[1] - (a[1] + t * ty));
}

}  // namespace orthopd
