#include "orthopd/discretization/loading.hpp"

#include <algorithm>

namespace orthopd {

double GripLoading::speed(double t) const {
  if (ramp > 0 && t < ramp) return velocity * t / ramp;
  return velocity;
}

double GripLoading::displacement(double t) const {
  if (ramp > 0 && t < ramp) return 0.5 * velocity * t * t / ramp;
  return ramp > 0 ? velocity * (t - 0.5 * ramp) : velocity * t;
}

double GripLoading::acceleration(double t) const { return (ramp > 0 && t < ramp) ? velocity / ramp : 0.0; }

void GripLoading::hold(const GripPoint& p, double u, double v, Fields& f) const {
  FieldArray& u_axis = axis == 0 ? f.ux : f.uy;
  FieldArray& v_axis = axis == 0 ? f.vx : f.vy;
  u_axis[p.index] = p.sign * u;
  v_axis[p.index] = p.sign * v;
  if (clamp_transverse) {
    FieldArray& u_other = axis == 0 ? f.uy : f.ux;
    FieldArray& v_other = axis == 0 ? f.vy : f.vx;
    u_other[p.index] = 0.0;
    v_other[p.index] = 0.0;
  }
}

void GripLoading::apply(double t, Fields& f) const {
  const double u = displacement(t), v = speed(t);
  for (std::int32_t i : negative) hold({i, -1.0}, u, v, f);
  for (std::int32_t i : positive) hold({i, +1.0}, u, v, f);
}

std::vector<GripPoint> GripLoading::in_storage_order() const {
  std::vector<GripPoint> all;
  for (std::int32_t i : negative) all.push_back({i, -1.0});
  for (std::int32_t i : positive) all.push_back({i, +1.0});
  // A point in both grips (a plate no wider than two horizons) is held by the positive
  // one last, as apply does: a stable sort keeps that order.
  std::stable_sort(all.begin(), all.end(), [](const GripPoint& a, const GripPoint& b) { return a.index < b.index; });
  return all;
}

GripLoading build_grips(const Scene& scene, const Lattice& lat) {
  GripLoading g;
  g.axis = scene.loading.grips == Grips::left_right ? 0 : 1;
  g.velocity = scene.loading.velocity;
  g.ramp = scene.loading.ramp;
  g.clamp_transverse = scene.loading.clamp_transverse;
  const double half = 0.5 * (g.axis == 0 ? scene.plate.width : scene.plate.height);
  const double depth = scene.grip_depth();
  const std::vector<double>& coord = g.axis == 0 ? lat.x : lat.y;
  // Canonical order, so the grip lists do not depend on the storage order.
  for (std::int32_t i : lat.canonical) {
    if (coord[i] <= -half + depth) g.negative.push_back(i);
    if (coord[i] >= half - depth) g.positive.push_back(i);
  }
  return g;
}

void set_strain_rate_start(const GripLoading& g, const Lattice& lat, Fields& f) {
  const std::vector<double>& coord = g.axis == 0 ? lat.x : lat.y;
  // Inner faces of the grips: the velocity is +-v inside the grips, linear between them.
  double lo = -1e300, hi = 1e300;
  for (std::int32_t i : g.negative) lo = std::max(lo, coord[i]);
  for (std::int32_t i : g.positive) hi = std::min(hi, coord[i]);
  FieldArray& v_axis = g.axis == 0 ? f.vx : f.vy;
  const double v = g.velocity;  // the loader refuses a ramp with this mode
  for (std::size_t i = 0; i < lat.size(); ++i) {
    const double q = std::clamp((coord[i] - lo) / (hi - lo), 0.0, 1.0);
    v_axis[i] = v * (2.0 * q - 1.0);
  }
}

}  // namespace orthopd
