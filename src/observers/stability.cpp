#include "orthopd/observers/stability.hpp"

#include <cmath>

#include "support/format_g.hpp"

namespace orthopd {

std::string unstable_dt_warning(const Model& m) {
  if (!(m.dt > m.dt_crit)) return "";
  return "time.dt = " + format_g(m.dt) + " s is " + format_g(m.dt / m.dt_crit, 4) +
         " dt_crit, above the stable step dt_crit = " + format_g(m.dt_crit) +
         " s (paper Eq. 29), run only because time.allow_unstable_dt = true: the run may blow up";
}

std::string likely_cause(const Model& m) {
  const std::string ratio = "dt = " + format_g(m.dt / m.dt_crit, 4) + " dt_crit";
  if (m.dt > m.dt_crit) {
    return ratio + " is above the stable step dt_crit = " + format_g(m.dt_crit) +
           " s (paper Eq. 29, allowed by time.allow_unstable_dt): lower time.dt";
  }
  return ratio + " is within the stable step, so look for points pressed together (the contact "
                 "force is stiffer than Eq. 29 counts) or an extreme material; lower time.dt";
}

std::int32_t fastest_point(const Model& m, const Fields& f) {
  std::int32_t best = -1;
  double fastest = -1;
  for (std::int32_t i : m.lattice.canonical) {
    const double v2 = f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i];
    if (v2 > fastest || (best < 0 && !std::isfinite(v2))) {
      best = i;
      fastest = v2;
    }
  }
  return best;
}

}  // namespace orthopd
