#include "orthopd/bonds.hpp"

#include "orthopd/crack_cut.hpp"
#include "orthopd/weibull.hpp"

namespace orthopd {

std::size_t Bonds::bytes() const {
  return offset.size() * sizeof(offset[0]) + neighbor.size() * sizeof(neighbor[0]) +
         stencil.size() * sizeof(stencil[0]) + intact.size() * sizeof(intact[0]) +
         crit_stretch.size() * sizeof(double);
}

Bonds build_bonds(const Scene& scene, const Lattice& lat, const Stencil& st, const BondLaw& law) {
  Bonds bonds;
  const std::size_t n = lat.size();
  bonds.offset.resize(n + 1);
  bonds.neighbor.reserve(n * st.size());
  bonds.stencil.reserve(n * st.size());
  const double tol = 1e-9 * lat.dx;
  std::size_t cut_directed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bonds.offset[i] = static_cast<std::uint32_t>(bonds.neighbor.size());
    for (std::size_t k = 0; k < st.size(); ++k) {
      const std::int32_t j = lat.find(lat.ix[i] + st.a[k], lat.iy[i] + st.b[k]);
      if (j < 0) continue;
      const Vec2 p{lat.x[i], lat.y[i]}, q{lat.x[j], lat.y[j]};
      bool cut = false;
      for (const Crack& c : scene.cracks) cut = cut || crack_cuts(c, p, q, tol);
      bonds.neighbor.push_back(j);
      bonds.stencil.push_back(static_cast<std::uint16_t>(k));
      bonds.intact.push_back(cut ? 0 : 1);
      cut_directed += cut;
    }
  }
  bonds.offset[n] = static_cast<std::uint32_t>(bonds.neighbor.size());
  bonds.cut_by_cracks = cut_directed / 2;

  if (scene.material.weibull) {
    const Weibull& wb = *scene.material.weibull;
    std::vector<double> factor(n);
    for (std::size_t i = 0; i < n; ++i) factor[i] = weibull_factor(wb.m, wb.seed, lat.ix[i], lat.iy[i]);
    bonds.crit_stretch.resize(bonds.directed());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t b = bonds.offset[i]; b < bonds.offset[i + 1]; ++b) {
        const double mean = 0.5 * (factor[i] + factor[bonds.neighbor[b]]);  // symmetric in i, j
        bonds.crit_stretch[b] = law.crit_stretch[bonds.stencil[b]] * mean;
      }
    }
  }
  return bonds;
}

std::size_t broken_pairs(const Bonds& bonds) {
  std::size_t broken = 0;
  for (std::uint8_t mu : bonds.intact) broken += (mu == 0);
  return broken / 2;
}

}  // namespace orthopd
