#pragma once
// Storage for the arrays the vector kernels load and store a tile at a time.

#include <vector>

#include <xsimd/memory/xsimd_aligned_allocator.hpp>

namespace orthopd {

// 64-byte aligned: a tile's 8 doubles are then one cache line, not two. std::vector's
// allocations of these sizes start 16 bytes past a page, so every load of 8 split two
// lines.
template <class T>
using AlignedVector = std::vector<T, xsimd::aligned_allocator<T, 64>>;

}  // namespace orthopd
