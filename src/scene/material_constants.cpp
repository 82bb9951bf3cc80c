#include "orthopd/scene/material_constants.hpp"

#include <cmath>
#include <numbers>

namespace orthopd {

double crit_stretch_from_energy(double G0, double c0, double h, double delta, bool improved) {
  const double factor = improved ? 24.0 : 4.0;
  return std::sqrt(factor * G0 / (h * c0 * std::pow(delta, 4)));
}

double micromodulus_c0(const Material& mat, double h, double delta) {
  const double pi = std::numbers::pi, d3 = std::pow(delta, 3);
  switch (mat.model) {
    case MaterialModel::classical_isotropic: return 9.0 * mat.E1 / (pi * h * d3);
    case MaterialModel::improved_isotropic: return 315.0 * mat.E1 / (8.0 * pi * h * d3);
    case MaterialModel::improved_orthotropic: return 35.0 * mat.E1 * mat.E2 / ((mat.E1 - mat.E2 / 9.0) * pi * h * d3);
  }
  return 0.0;
}

}  // namespace orthopd
