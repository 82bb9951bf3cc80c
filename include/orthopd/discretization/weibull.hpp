#pragma once
// Weibull heterogeneity (paper Eq. 31, docs/model.md section 7): each point draws a factor w
// with mean 1. The draw is a pure function of the seed and the point's lattice
// coordinates, so it does not depend on storage order, thread count or partition.

#include <cstdint>

namespace orthopd {

// Uniform in (0, 1), from a counter-based hash (SplitMix64 finaliser) of seed and site.
double site_uniform(std::uint64_t seed, std::int32_t ix, std::int32_t iy);

// Weibull factor of shape m and scale 1/Gamma(1 + 1/m) (mean 1) for the site.
double weibull_factor(double m, std::uint64_t seed, std::int32_t ix, std::int32_t iy);

}  // namespace orthopd
