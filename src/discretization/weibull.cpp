#include "orthopd/discretization/weibull.hpp"

#include <cmath>

namespace orthopd {

namespace {
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

double site_uniform(std::uint64_t seed, std::int32_t ix, std::int32_t iy) {
  const std::uint64_t site = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(iy)) << 32) |
                             static_cast<std::uint32_t>(ix);
  const std::uint64_t h = mix(mix(seed) ^ site);
  return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
}

double weibull_factor(double m, std::uint64_t seed, std::int32_t ix, std::int32_t iy) {
  const double scale = 1.0 / std::tgamma(1.0 + 1.0 / m);
  return scale * std::pow(-std::log(site_uniform(seed, ix, iy)), 1.0 / m);
}

}  // namespace orthopd
