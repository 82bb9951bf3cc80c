#pragma once
// Small scenes built in code, shared by the unit and physics tiers.

#include <string>

#include "orthopd/scene/scene.hpp"

namespace orthopd::scenes {

// The smallest valid scene file: only required keys, 20 x 10 lattice sites; the [time]
// table comes last, so a test may append keys to it.
inline const std::string minimal_toml = R"(
[plate]
width = 4e-3
height = 2e-3

[lattice]
dx = 2e-4
horizon_ratio = 3.015

[material]
model = "improved-isotropic"
rho = 1800
E = 8.6e9
s0 = 0.02

[loading]
grips = "top-bottom"
velocity = 30

[time]
end = 2e-5
)";

// A flawless improved-isotropic plate that does not break (s0 = 1), grips top and bottom.
inline Scene elastic_plate(double width = 20e-3, double height = 20e-3, double dx = 0.5e-3) {
  Scene s;
  s.name = "elastic-plate";
  s.source_path = "(test)";
  s.plate = {width, height, 1e-3};
  s.lattice = {dx, 3.015};
  s.material.model = MaterialModel::improved_isotropic;
  s.material.E1 = s.material.E2 = 8.6e9;
  s.material.rho = 1800;
  s.material.s_m0 = s.material.s_a0 = 1.0;
  s.loading.grips = Grips::top_bottom;
  s.loading.velocity = 1.0;
  s.time.end = 2e-6;
  s.contact.enabled = false;
  s.metrics.interval = 1e-7;
  return s;
}

// The orthotropic material of the paper's concrete plates (E1 = 2 E2), fibers at theta.
inline Scene orthotropic_plate(double theta_deg, double ratio = 3.015) {
  Scene s = elastic_plate();
  s.lattice.horizon_ratio = ratio;
  s.material.model = MaterialModel::improved_orthotropic;
  s.material.E1 = 17.2e9;
  s.material.E2 = 8.6e9;
  s.material.theta_deg = theta_deg;
  return s;
}

// The scene made orthotropic (E1 = 2 E2) with its fibers at theta on the lattice turned
// with them (lattice.orientation, docs/model.md section 18): at 30 deg, which no bond of the
// axis-aligned lattice follows, the lattice is turned by 30 deg.
inline Scene on_turned_lattice(Scene s, double theta_deg = 30.0,
                               LatticeOrientation orientation = LatticeOrientation::fibers) {
  s.material.model = MaterialModel::improved_orthotropic;
  s.material.E1 = 17.2e9;
  s.material.E2 = 8.6e9;
  s.material.theta_deg = theta_deg;
  s.lattice.orientation = orientation;
  return s;
}

// A small plate (40 x 24 sites) with a central crack and a hole that starts to break after
// about 1.5 us: damage that changes between output times.
inline Scene breaking_plate() {
  Scene s = elastic_plate(20e-3, 12e-3, 0.5e-3);
  s.name = "breaking-plate";
  s.material.s_m0 = s.material.s_a0 = 0.01;
  s.loading.velocity = 20;
  s.cracks.push_back({{-2e-3, 0.0}, {2e-3, 0.0}});
  s.holes.push_back({{6e-3, 0.0}, 1.5e-3});
  s.time.dt = 2e-8;
  s.time.end = 3e-6;
  return s;
}

// The paper's cantilever (section 5.1: 1.2 m x 0.3 m, E = 19 GPa, delta = 3 dx), clamped
// on the left, at a coarse dx (10 mm: 120 x 30 = 3,600 points), one 10 kN increment.
inline Scene beam(MaterialModel model = MaterialModel::improved_isotropic, double dx = 10e-3) {
  Scene s;
  s.name = "beam";
  s.source_path = "(test)";
  s.plate = {1.2, 0.3, 1.0};
  s.lattice = {dx, 3.0};
  s.material.model = model;
  s.material.E1 = s.material.E2 = 19e9;
  s.material.rho = 2400;
  s.material.s_m0 = s.material.s_a0 = 1.0;
  s.contact.enabled = false;
  QuasiStatic q;
  q.clamp = ClampedEnd::left;
  q.load_step = 1e4;
  q.load_max = 1e4;
  s.quasi_static = q;
  return s;
}

}  // namespace orthopd::scenes
