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
  // The displacements rounded to single precision, which the mixed-precision kernel's bonds
  // read (docs/model.md section 19): that kernel fills them; empty in any other run.
  AlignedVector<float> ux_single, uy_single;

  explicit Fields(std::size_t n = 0) : ux(n, 0.0), uy(n, 0.0), vx(n, 0.0), vy(n, 0.0), fx(n, 0.0), fy(n, 0.0) {}
  std::size_t size() const { return ux.size(); }
};

// ux_single, uy_single = ux, uy rounded to nearest, on the points [begin, end).
inline void round_displacements(Fields& f, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    f.ux_single[i] = float(f.ux[i]);
    f.uy_single[i] = float(f.uy[i]);
  }
}

}  // namespace orthopd
