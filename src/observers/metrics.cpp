#include "orthopd/observers/metrics.hpp"

#include "orthopd/discretization/communicator.hpp"
#include "orthopd/model/archive.hpp"
#include "orthopd/observers/damage.hpp"
#include "orthopd/observers/reach.hpp"
#include "orthopd/support/exact_sum.hpp"

#include <cmath>
#include <numbers>

namespace orthopd {

namespace {
// Points with phi above this form the clusters that t_edge follows (docs/model.md section 13).
constexpr double cluster_threshold = 0.2;
}  // namespace

CrackObserver::CrackObserver(const Model& model)
    : model_(model), initially_intact_(model.bonds.intact), grip_ends_(model.bonds.points, 0) {
  for (const std::int32_t i : model.grips.negative) grip_ends_[std::size_t(i)] |= negative_grip;
  for (const std::int32_t i : model.grips.positive) grip_ends_[std::size_t(i)] |= positive_grip;
}

bool CrackObserver::broke_since_start(const Bonds& bonds, std::size_t i, std::size_t k) const {
  const std::size_t byte = bonds.flag_byte(i, k);
  return (initially_intact_[byte] & ~bonds.intact[byte] & bonds.flag_bit(i)) != 0;
}

std::int64_t CrackObserver::damage_points(const std::vector<double>& phi) const {
  // Each rank counts its own points, on every thread: integer sums, the same whatever the
  // thread and rank counts.
  std::int64_t count = 0;
  const Decomposition& d = model_.domain;
#pragma omp parallel for schedule(static) reduction(+ : count)
  for (std::int64_t i = std::int64_t(d.point_begin); i < std::int64_t(d.point_end); ++i)
    count += phi[std::size_t(i)] > damage_point_threshold;
  Communicator::world().sum(&count, 1);
  return count;
}

void CrackObserver::bonds_broke(double t, const Bonds& bonds) {
  state_.bonds_broke_since_search = true;
  if (state_.times.t_break) return;
  state_.times.t_break = t;
  // Where: the first newly broken bond in canonical order of its first point, the first
  // of each rank's own.
  const Lattice& lat = model_.lattice;
  const Decomposition& d = model_.domain;
  const auto first_broken = [&]() -> std::int64_t {
    for (std::size_t c = 0; c < lat.canonical.size(); ++c) {
      const std::size_t i = std::size_t(lat.canonical[c]);
      if (!d.owns(i)) continue;
      for (std::size_t k = 0; k < bonds.family; ++k)
        if (broke_since_start(bonds, i, k)) return std::int64_t(c * bonds.family + k);
    }
    return INT64_MAX;
  };
  const std::int64_t key = Communicator::world().min(first_broken());
  if (key == INT64_MAX) return;
  const std::int32_t i = lat.canonical[std::size_t(key) / bonds.family];
  const std::int32_t j = bonds.neighbor[bonds.slot(std::size_t(i), std::size_t(key) % bonds.family)];
  state_.times.break_where = {0.5 * (lat.x[i] + lat.x[j]), 0.5 * (lat.y[i] + lat.y[j])};
}

void CrackObserver::sample(double t, const std::vector<double>& phi) {
  std::int64_t all = 0, flaw = 0, cluster = 0;
  const Decomposition& d = model_.domain;
#pragma omp parallel for schedule(static) reduction(+ : all, flaw, cluster)
  for (std::int64_t ii = std::int64_t(d.point_begin); ii < std::int64_t(d.point_end); ++ii) {
    const std::size_t i = std::size_t(ii);
    const bool damaged = phi[i] > damage_point_threshold;
    all += damaged;
    flaw += damaged && model_.near_flaw[i];
    cluster += phi[i] > cluster_threshold;
  }
  std::int64_t counts[3] = {all, flaw, cluster};
  Communicator::world().sum(counts, 3);
  all = counts[0], flaw = counts[1], cluster = counts[2];
  if (state_.first_sample) {
    // At t = 0 phi holds every point's damage (the recorder's first), which a checkpoint keeps.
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
  // Clusters: points with phi > 0.2 joined when they are in each other's family, grown from
  // the points within delta of a flaw; the crack reached an edge when one is within delta of it.
  const auto passes = [&](std::size_t i) { return phi[i] > cluster_threshold; };
  const auto any_bond = [](std::size_t, std::size_t, std::int32_t) { return true; };
  const auto near_flaw = [&](std::size_t i) { return model_.near_flaw[i] != 0; };
  const auto near_edge = [&](std::size_t i) { return model_.near_edge[i] != 0; };
  return walk_reaches(model_, passes, any_bond, near_flaw, near_edge);
}

bool CrackObserver::grips_disconnected(const std::vector<double>& phi) const {
  // A walk from the undamaged points of one grip over intact bonds between undamaged points.
  const Bonds& bonds = model_.bonds;
  const auto passes = [&](std::size_t i) { return phi[i] <= damage_point_threshold; };
  const auto intact = [&](std::size_t i, std::size_t k, std::int32_t) { return bonds.is_intact(i, k); };
  const auto negative = [&](std::size_t i) { return (grip_ends_[i] & negative_grip) != 0; };
  const auto positive = [&](std::size_t i) { return (grip_ends_[i] & positive_grip) != 0; };
  return !walk_reaches(model_, passes, intact, negative, positive);
}

}  // namespace orthopd

namespace orthopd {

CrackPath CrackObserver::path(const std::vector<double>& phi) const {
  CrackPath p;
  const Bonds& bonds = model_.bonds;
  const Stencil& st = model_.stencil;
  // Orientation tensor of the broken bond directions (each pair seen from both ends), and
  // the new damage points' second moments: exact sums over each rank's own points, the
  // same bits in any storage order and on any number of ranks.
  const Decomposition& d = model_.domain;
  ExactSum sums[5];                 // txx, tyy, txy, sx, sy
  std::int64_t counts[2] = {0, 0};  // directed broken bonds, new damage points
  for (std::size_t i = d.point_begin; i < d.point_end; ++i) {
    for (std::size_t k = 0; k < bonds.family; ++k) {
      if (!broke_since_start(bonds, i, k)) continue;
      const double nx = st.xi_x[k] / st.length[k], ny = st.xi_y[k] / st.length[k];
      sums[0].add(nx * nx);
      sums[1].add(ny * ny);
      sums[2].add(nx * ny);
      ++counts[0];
    }
    if (phi[i] > damage_point_threshold && !(i < state_.initially_damaged.size() && state_.initially_damaged[i])) {
      sums[3].add(model_.lattice.x[i] * model_.lattice.x[i]);
      sums[4].add(model_.lattice.y[i] * model_.lattice.y[i]);
      ++counts[1];
    }
  }
  const Communicator& world = Communicator::world();
  world.sum(sums, 5);
  world.sum(counts, 2);
  const double txx = sums[0].value(), tyy = sums[1].value(), txy = sums[2].value();
  const std::size_t directed = std::size_t(counts[0]), n = std::size_t(counts[1]);
  p.broken_by_stretch = directed / 2;
  if (directed > 0) {
    const double bond_angle = 0.5 * std::atan2(2 * txy, txx - tyy);  // dominant broken-bond direction
    double crack = (bond_angle + 0.5 * std::numbers::pi) * 180.0 / std::numbers::pi;
    crack = std::fmod(crack + 360.0, 180.0);
    p.direction_deg = crack;
    p.alignment = std::hypot(txx - tyy, 2 * txy) / (txx + tyy);
  }
  if (n > 0) {
    p.damage_x_rms = std::sqrt(sums[3].value() / double(n));
    p.damage_y_rms = std::sqrt(sums[4].value() / double(n));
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
