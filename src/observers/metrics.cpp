#include "orthopd/observers/metrics.hpp"

#include "orthopd/model/archive.hpp"
#include "orthopd/observers/damage.hpp"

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
  // Counts on every thread: integer sums, the same whatever the thread count.
  std::int64_t count = 0;
  const std::int64_t n = std::int64_t(phi.size());
#pragma omp parallel for schedule(static) reduction(+ : count)
  for (std::int64_t i = 0; i < n; ++i) count += phi[std::size_t(i)] > damage_point_threshold;
  return count;
}

void CrackObserver::bonds_broke(double t, const Bonds& bonds) {
  state_.bonds_broke_since_search = true;
  if (state_.times.t_break) return;
  state_.times.t_break = t;
  // Where: the first newly broken bond in canonical order of its first point.
  const Lattice& lat = model_.lattice;
  for (std::int32_t i : lat.canonical) {
    for (std::size_t k = 0; k < bonds.family; ++k) {
      if (broke_since_start(bonds, i, k)) {
        const std::int32_t j = bonds.neighbor[bonds.slot(i, k)];
        state_.times.break_where = {0.5 * (lat.x[i] + lat.x[j]), 0.5 * (lat.y[i] + lat.y[j])};
        return;
      }
    }
  }
}

void CrackObserver::sample(double t, const std::vector<double>& phi) {
  std::int64_t all = 0, flaw = 0, cluster = 0;
  const std::int64_t n = std::int64_t(phi.size());
#pragma omp parallel for schedule(static) reduction(+ : all, flaw, cluster)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const std::size_t i = std::size_t(ii);
    const bool damaged = phi[i] > damage_point_threshold;
    all += damaged;
    flaw += damaged && model_.near_flaw[i];
    cluster += phi[i] > cluster_threshold;
  }
  if (state_.first_sample) {
    state_.first_sample = false;
    state_.initially_damaged.resize(phi.size());
    for (std::size_t i = 0; i < phi.size(); ++i) state_.initially_damaged[i] = phi[i] > damage_point_threshold;
    state_.initial_all = all;
    state_.initial_flaw = flaw;
  }
  if (!state_.times.t_init && all > state_.initial_all) state_.times.t_init = t;
  if (!state_.times.t_init_flaw && model_.scene.has_flaws() && flaw > state_.initial_flaw) state_.times.t_init_flaw = t;
  // The graph searches run only while their metric is open and what they read has changed
  // (docs/model.md section 13): t_edge reads the points with phi > 0.2, t_fail the damage
  // points and the intact bonds.
  if (!state_.times.t_edge && model_.scene.has_flaws() && cluster != state_.last_cluster_count) {
    state_.last_cluster_count = cluster;
    if (cluster_reaches_edge(phi)) state_.times.t_edge = t;
  }
  if (!state_.times.t_fail && (all != state_.last_damage_count || state_.bonds_broke_since_search)) {
    state_.last_damage_count = all;
    state_.bonds_broke_since_search = false;
    if (grips_disconnected(phi)) state_.times.t_fail = t;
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
    if (phi[i] > damage_point_threshold && !(i < state_.initially_damaged.size() && state_.initially_damaged[i])) {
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

void CrackTimes::visit(Archive& a) {
  a.field("t_break", t_break);
  a.field("break_where", break_where);
  a.field("t_init", t_init);
  a.field("t_init_flaw", t_init_flaw);
  a.field("t_edge", t_edge);
  a.field("t_fail", t_fail);
}

void CrackPath::visit(Archive& a) {
  a.field("at", at);
  a.field("broken_by_stretch", broken_by_stretch);
  a.field("direction_deg", direction_deg);
  a.field("alignment", alignment);
  a.field("damage_y_rms", damage_y_rms);
  a.field("damage_x_rms", damage_x_rms);
}

void DamageCount::visit(Archive& a) {
  a.field("t", t);
  a.field("count", count);
}

void CrackObserver::State::visit(Archive& a) {
  a.group("times", times);
  a.field("first_sample", first_sample);
  a.per_point("initially_damaged", initially_damaged, /*may_be_empty=*/true);
  a.field("initial_all", initial_all);
  a.field("initial_flaw", initial_flaw);
  a.field("last_cluster_count", last_cluster_count);
  a.field("last_damage_count", last_damage_count);
  a.field("bonds_broke_since_search", bonds_broke_since_search);
}

}  // namespace orthopd
