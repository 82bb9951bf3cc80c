#pragma once
// The instruction sets the force kernel is compiled for, and the one a run uses.
// Every variant computes the same numbers bit for bit (same operations, same order, no
// fused multiply-add), so the choice changes only the speed.

#include <string>
#include <vector>

namespace orthopd {

enum class Isa { scalar, sse2, avx2, avx512 };

const char* to_string(Isa isa);

// "auto", "scalar", "sse2", "avx2" or "avx512"; throws InputError naming the choices.
// "auto" is the widest available.
Isa parse_isa(const std::string& name);

// Variants this build has and this CPU (and OS) can run, scalar first.
std::vector<Isa> available_isas();

// The widest of available_isas().
Isa best_isa();

bool isa_available(Isa isa);

// Size of this CPU's level-2 cache per core (1 MB when the system does not say).
std::size_t l2_cache_bytes();

}  // namespace orthopd
