#pragma once
// Local damage phi_i = 1 - sum_j mu_ij w_ij V_j / sum_j w_ij V_j (paper Eq. 13); bonds cut
// by pre-existing cracks count as broken.

#include <vector>

#include "orthopd/model/model.hpp"

namespace orthopd {

// Fills phi (one value per stored point) at this process's points (all, or an MPI rank's
// own) and its ghosts: a rank computes its own and receives its ghosts'.
void compute_damage(const Model& model, std::vector<double>& phi);

// A "damage point" has phi > 0.5 (paper section 6.4).
constexpr double damage_point_threshold = 0.5;

}  // namespace orthopd
