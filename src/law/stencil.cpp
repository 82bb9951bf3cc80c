#include "orthopd/law/stencil.hpp"

#include "orthopd/law/law.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace orthopd {

double partial_volume_weight(double L, double delta, double dx) {
  const double r = 0.5 * dx;
  if (L <= delta - r) return 1.0;
  if (L <= delta) return (delta + r - L) / (2.0 * r);
  return 0.0;
}

bool parallel_to(double xi_x, double xi_y, double theta_rad) {
  const double len = std::hypot(xi_x, xi_y);
  const double sine = (xi_x * std::sin(theta_rad) - xi_y * std::cos(theta_rad)) / len;
  return std::abs(sine) < 1e-6;
}

std::array<double, 2> squared_direction(const Stencil& st, std::size_t k) {
  const double a = st.a[k], b = st.b[k], n2 = a * a + b * b;
  const double ex = st.cos_r * a - st.sin_r * b, ey = st.sin_r * a + st.cos_r * b;
  return {ex * ex / n2, ey * ey / n2};
}

std::array<double, 2> cos_sin_of_turn(double rotation_deg) {
  const double r = rotation_deg * std::numbers::pi / 180;
  return {std::cos(r), std::sin(r)};
}

Stencil build_stencil(double dx, double horizon_ratio, double rotation_deg) {
  Stencil st;
  st.dx = dx;
  const auto [c, s] = cos_sin_of_turn(rotation_deg);
  st.cos_r = c;
  st.sin_r = s;
  st.delta = horizon_ratio * dx;
  const double limit = horizon_ratio * horizon_ratio + 1e-9;
  const auto reach = static_cast<std::int32_t>(std::floor(horizon_ratio + 1e-9));
  for (std::int32_t b = -reach; b <= reach; ++b) {
    for (std::int32_t a = -reach; a <= reach; ++a) {
      if ((a == 0 && b == 0) || double(a * a + b * b) > limit) continue;
      st.a.push_back(a);
      st.b.push_back(b);
      st.forward.push_back(b > 0 || (b == 0 && a > 0));
      // Turned as the lattice turns its sites (Lattice::to_plate).
      const double u = a * dx, v = b * dx;
      st.xi_x.push_back(st.cos_r * u - st.sin_r * v);
      st.xi_y.push_back(st.sin_r * u + st.cos_r * v);
      // The length correctly rounded; 1/L and 1/L^2 as inverse_sqrt gives them, and L/l at
      // rest as the kernel computes a deformed bond's (law.hpp: deform), so the reference
      // state has s = 0 and no force exactly. The weight takes the correctly rounded
      // distance, so a horizon ending exactly on an offset keeps weight 1/2.
      const double l2 = st.xi_x.back() * st.xi_x.back() + st.xi_y.back() * st.xi_y.back();
      const double L = std::sqrt(l2), inv_L = inverse_sqrt(l2);
      st.length.push_back(L);
      st.inv_length.push_back(inv_L);
      st.inv_length_sq.push_back(inv_L * inv_L);
      st.rest_root.push_back(deform(st.reference(st.size() - 1), 0.0, 0.0).root);
      st.weight.push_back(partial_volume_weight(std::min(L, st.delta), st.delta, dx));
    }
  }
  if (st.size() > 65535) throw std::length_error("stencil: horizon too large");
  st.reverse.resize(st.size());
  for (std::size_t k = 0; k < st.size(); ++k) {
    for (std::size_t q = 0; q < st.size(); ++q) {
      if (st.a[q] == -st.a[k] && st.b[q] == -st.b[k]) st.reverse[k] = static_cast<std::uint16_t>(q);
    }
  }
  return st;
}

}  // namespace orthopd
