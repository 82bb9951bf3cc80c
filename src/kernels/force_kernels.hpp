#pragma once
// Entry points of each build of the force and damage kernels (internal to the library).

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "orthopd/discretization/bonds.hpp"
#include "orthopd/discretization/fields.hpp"
#include "orthopd/kernels/forces.hpp"
#include "orthopd/law/law.hpp"
#include "orthopd/law/stencil.hpp"

namespace orthopd::kernels {

struct ForceArgs {
  const Stencil& stencil;
  const BondLaw& law;
  Bonds& bonds;
  Fields& fields;
  double* point_energy;  // null: no energy
  bool contact, per_bond_stretch, per_bond_stiffness;
  std::size_t tile_begin, tile_end;  // the tiles whose points get forces
  StepOpening* opening;              // null, or the step's opening to do first (vector builds only)
  std::size_t point_begin() const { return std::min(tile_begin * Bonds::tile, bonds.points); }
  std::size_t point_end() const { return std::min(tile_end * Bonds::tile, bonds.points); }
};

struct DamageArgs {
  const Bonds& bonds;
  const BondLaw& law;
  const std::vector<double>& damage_norm;
  std::vector<double>& phi;
  TileRange tiles;  // the points of these
};

// Calls f(contact, per_bond_stretch, per_bond_stiffness, energy) with each option as a
// std::bool_constant, so a kernel is instantiated once per combination and a scene runs the
// one it needs.
template <class F>
decltype(auto) with_options(const ForceArgs& a, F&& f) {
  auto energy = [&](auto contact, auto stretch, auto scaled) -> decltype(auto) {
    return a.point_energy ? f(contact, stretch, scaled, std::true_type{})
                          : f(contact, stretch, scaled, std::false_type{});
  };
  auto scaled = [&](auto contact, auto stretch) -> decltype(auto) {
    return a.per_bond_stiffness ? energy(contact, stretch, std::true_type{})
                                : energy(contact, stretch, std::false_type{});
  };
  auto stretch = [&](auto contact) -> decltype(auto) {
    return a.per_bond_stretch ? scaled(contact, std::true_type{}) : scaled(contact, std::false_type{});
  };
  return a.contact ? stretch(std::true_type{}) : stretch(std::false_type{});
}

// The scalar reference over the points [begin, end).
std::int64_t forces_scalar(const ForceArgs& a, std::size_t begin, std::size_t end);
void damage_scalar(const DamageArgs& a, std::size_t begin, std::size_t end);

// Vector builds over the tiles [tile_begin, tile_end) (they leave a last partial tile to the
// scalar loop).
std::int64_t forces_sse2(const ForceArgs& a);
std::int64_t forces_avx2(const ForceArgs& a);
std::int64_t forces_avx512(const ForceArgs& a);
// The mixed-precision builds (law_single.hpp): the scalar reference over the points
// [begin, end), and the vector builds over the tiles, which read Fields::ux_single and
// uy_single as they are.
std::int64_t forces_single_scalar(const ForceArgs& a, std::size_t begin, std::size_t end);
std::int64_t forces_single_sse2(const ForceArgs& a);
std::int64_t forces_single_avx2(const ForceArgs& a);
std::int64_t forces_single_avx512(const ForceArgs& a);

void damage_sse2(const DamageArgs& a);
void damage_avx2(const DamageArgs& a);
void damage_avx512(const DamageArgs& a);

}  // namespace orthopd::kernels
