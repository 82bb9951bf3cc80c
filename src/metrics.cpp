#include "orthopd/metrics.hpp"

#include "orthopd/damage.hpp"

#include <cmath>
#include <numbers>

namespace orthopd {

namespace {
// Points with phi above this form the clusters that t_edge follows (docs/model.md section 13).
constexpr double cluster_threshold = 0.2;
}  // namespace

CrackObserver::CrackObserver(const Model& model) : model_(model), initially_intact_(model.bonds.intact) {}

bool CrackObserver::broke_since_start(const Bonds& bonds, std::size_t i, std::size_t k) const {
  const std::size_t byte = bonds.flag_byte(i, k);
  return (initially_intact_[byte] & ~bonds.intact[byte] & bonds.flag_bit(i)) != 0;
}

std::int64_t CrackObserver::damage_points(const std::vector<double>& phi) const {
  std::int64_t count = 0;
  for (double p : phi) count += p > damage_point_threshold;
  return count;
}

void CrackObserver::bonds_broke(double t, const Bonds& bonds) {
  if (times_.t_break) return;
  times_.t_break = t;
  // Where: the first newly broken bond in canonical order of its first point.
  const Lattice& lat = model_.lattice;
  for (std::int32_t i : lat.canonical) {
    for (std::size_t k = 0; k < bonds.family; ++k) {
      if (broke_since_start(bonds, i, k)) {
        const std::int32_t j = bonds.neighbor[bonds.slot(i, k)];
        times_.break_where = {0.5 * (lat.x[i] + lat.x[j]), 0.5 * (lat.y[i] + lat.y[j])};
        return;
      }
    }
  }
}

void CrackObserver::sample(double t, const std::vector<double>& phi) {
  std::int64_t all = 0, flaw = 0, cluster = 0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    const bool damaged = phi[i] > damage_point_threshold;
    all += damaged;
    flaw += damaged && model_.near_flaw[i];
    cluster += phi[i] > cluster_threshold;
  }
  if (first_sample_) {
    first_sample_ = false;
    initially_damaged_.resize(phi.size());
    for (std::size_t i = 0; i < phi.size(); ++i) initially_damaged_[i] = phi[i] > damage_point_threshold;
    initial_all_ = all;
    initial_flaw_ = flaw;
  }
  if (!times_.t_init && all > initial_all_) times_.t_init = t;
  if (!times_.t_init_flaw && model_.scene.has_flaws() && flaw > initial_flaw_) times_.t_init_flaw = t;
  // The graph searches run only while their metric is open and the damage has changed.
  if (!times_.t_edge && model_.scene.has_flaws() && cluster != last_cluster_count_) {
    last_cluster_count_ = cluster;
    if (cluster_reaches_edge(phi)) times_.t_edge = t;
  }
  if (!times_.t_fail && all != last_damage_count_) {
    last_damage_count_ = all;
    if (all > 0 && grips_disconnected(phi)) times_.t_fail = t;
  }
}

bool CrackObserver::cluster_reaches_edge(const std::vector<double>& phi) const {
  // Clusters: points with phi > 0.2 joined when they are in each other's family.
  const Bonds& bonds = model_.bonds;
  std::vector<std::uint8_t> seen(phi.size(), 0);
  std::vector<std::int32_t> stack;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    if (model_.near_flaw[i] && phi[i] > cluster_threshold) {
      seen[i] = 1;
      stack.push_back(static_cast<std::int32_t>(i));
    }
  }
  while (!stack.empty()) {
    const std::int32_t i = stack.back();
    stack.pop_back();
    if (model_.near_edge[i]) return true;
    bonds.for_each_bond(i, [&](std::size_t, std::int32_t j) {
      if (!seen[j] && phi[j] > cluster_threshold) {
        seen[j] = 1;
        stack.push_back(j);
      }
    });
  }
  return false;
}

bool CrackObserver::grips_disconnected(const std::vector<double>& phi) const {
  // Walk from the undamaged points of one grip over intact bonds between undamaged points.
  const Bonds& bonds = model_.bonds;
  std::vector<std::uint8_t> seen(phi.size(), 0);
  std::vector<std::int32_t> stack;
  for (std::int32_t i : model_.grips.negative) {
    if (phi[i] <= damage_point_threshold) {
      seen[i] = 1;
      stack.push_back(i);
    }
  }
  std::vector<std::uint8_t> target(phi.size(), 0);
  for (std::int32_t i : model_.grips.positive) target[i] = 1;
  while (!stack.empty()) {
    const std::int32_t i = stack.back();
    stack.pop_back();
    if (target[i]) return false;
    bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      if (bonds.is_intact(i, k) && !seen[j] && phi[j] <= damage_point_threshold) {
        seen[j] = 1;
        stack.push_back(j);
      }
    });
  }
  return true;
}

}  // namespace orthopd

namespace orthopd {

CrackPath CrackObserver::path(const std::vector<double>& phi) const {
  CrackPath p;
  const Bonds& bonds = model_.bonds;
  const Stencil& st = model_.stencil;
  // Orientation tensor of the broken bond directions (each pair seen from both ends).
  // Both sums run in canonical point order: the same bits in any storage order.
  const std::vector<std::int32_t>& canonical = model_.lattice.canonical;
  double txx = 0, tyy = 0, txy = 0;
  std::size_t directed = 0;
  for (const std::int32_t point : canonical) {
    const std::size_t i = std::size_t(point);
    for (std::size_t k = 0; k < bonds.family; ++k) {
      if (!broke_since_start(bonds, i, k)) continue;
      const double nx = st.xi_x[k] / st.length[k], ny = st.xi_y[k] / st.length[k];
      txx += nx * nx;
      tyy += ny * ny;
      txy += nx * ny;
      ++directed;
    }
  }
  p.broken_by_stretch = directed / 2;
  if (directed > 0) {
    const double bond_angle = 0.5 * std::atan2(2 * txy, txx - tyy);  // dominant broken-bond direction
    double crack = (bond_angle + 0.5 * std::numbers::pi) * 180.0 / std::numbers::pi;
    crack = std::fmod(crack + 360.0, 180.0);
    p.direction_deg = crack;
    p.alignment = std::hypot(txx - tyy, 2 * txy) / (txx + tyy);
  }
  double sx = 0, sy = 0;
  std::size_t n = 0;
  for (const std::int32_t point : canonical) {
    const std::size_t i = std::size_t(point);
    if (phi[i] > damage_point_threshold && !(i < initially_damaged_.size() && initially_damaged_[i])) {
      sx += model_.lattice.x[i] * model_.lattice.x[i];
      sy += model_.lattice.y[i] * model_.lattice.y[i];
      ++n;
    }
  }
  if (n > 0) {
    p.damage_x_rms = std::sqrt(sx / n);
    p.damage_y_rms = std::sqrt(sy / n);
  }
  return p;
}

}  // namespace orthopd
