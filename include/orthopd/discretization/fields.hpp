#pragma once
// Per-point state as structure-of-arrays: displacement, velocity and the force density
// (sum over the family of F_ij, N/m^3) of every stored point.

#include "orthopd/support/aligned_vector.hpp"

namespace orthopd {

using FieldArray = AlignedVector<double>;  // one value per stored point

struct Fields {
  FieldArray ux, uy;  // m
  FieldArray vx, vy;  // m/s
  FieldArray fx, fy;  // N/m^3

  explicit Fields(std::size_t n = 0) : ux(n, 0.0), uy(n, 0.0), vx(n, 0.0), vy(n, 0.0), fx(n, 0.0), fy(n, 0.0) {}
  std::size_t size() const { return ux.size(); }
};

}  // namespace orthopd
