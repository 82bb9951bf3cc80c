#pragma once
// Morton (Z-order) codes of 2D lattice coordinates: points close on the plate get close
// indices, so a point's family sits in a few cache lines.

#include <cstdint>

namespace orthopd {

// Spreads the low 32 bits of v so that bit k moves to bit 2k.
constexpr std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0xffffffffULL;
  v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
  v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
  v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | (v << 2)) & 0x3333333333333333ULL;
  v = (v | (v << 1)) & 0x5555555555555555ULL;
  return v;
}

constexpr std::uint64_t morton_code(std::uint32_t ix, std::uint32_t iy) {
  return spread_bits(ix) | (spread_bits(iy) << 1);
}

}  // namespace orthopd
