#pragma once
// The TOML spellings of the scene's enumerations: the reader maps them to values, the
// schema lists them (scene_schema.hpp) and to_string writes them.

#include <cstddef>
#include <string>
#include <vector>

#include "orthopd/scene/scene.hpp"

namespace orthopd::detail {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

inline constexpr EnumName<MaterialModel> model_names[] = {
    {MaterialModel::classical_isotropic, "classical-isotropic"},
    {MaterialModel::improved_isotropic, "improved-isotropic"},
    {MaterialModel::improved_orthotropic, "improved-orthotropic"},
};
inline constexpr EnumName<SurfaceCorrection> surface_correction_names[] = {
    {SurfaceCorrection::none, "none"},
    {SurfaceCorrection::energy, "energy"},
};
inline constexpr EnumName<LatticeOrientation> orientation_names[] = {
    {LatticeOrientation::axes, "axes"},
    {LatticeOrientation::fibers, "fibers"},
    {LatticeOrientation::fibers_diagonal, "fibers-diagonal"},
};
inline constexpr EnumName<Precision> precision_names[] = {
    {Precision::double_precision, "double"},
    {Precision::mixed, "mixed"},
};
inline constexpr EnumName<Grips> grips_names[] = {
    {Grips::top_bottom, "top-bottom"},
    {Grips::left_right, "left-right"},
};
inline constexpr EnumName<LoadMode> mode_names[] = {
    {LoadMode::edge_velocity, "edge-velocity"},
    {LoadMode::strain_rate, "strain-rate"},
};
inline constexpr EnumName<ClampedEnd> clamp_names[] = {
    {ClampedEnd::left, "left"},
    {ClampedEnd::right, "right"},
};
inline constexpr EnumName<StaticSolver> solver_names[] = {
    {StaticSolver::dynamic_relaxation, "dynamic-relaxation"},
    {StaticSolver::conjugate_gradient, "conjugate-gradient"},
};
// output.fields: the fields fields.h5 can hold.
inline const std::vector<std::string>& field_names() {
  static const std::vector<std::string> names{"displacement", "damage", "velocity", "intact_bonds"};
  return names;
}

template <class E, std::size_t N>
const char* name_of(E value, const EnumName<E> (&names)[N]) {
  for (const auto& n : names)
    if (n.value == value) return n.name;
  return "?";
}

template <class E, std::size_t N>
std::vector<std::string> names_of(const EnumName<E> (&names)[N]) {
  std::vector<std::string> out;
  for (const auto& n : names) out.emplace_back(n.name);
  return out;
}

}  // namespace orthopd::detail
