#include "orthopd/kernels/simd_isa.hpp"

#include <algorithm>

#include <unistd.h>

#include <xsimd/xsimd.hpp>

#include "orthopd/support/errors.hpp"

namespace orthopd {

const char* to_string(Isa isa) {
  switch (isa) {
    case Isa::scalar: return "scalar";
    case Isa::sse2: return "sse2";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
  }
  return "?";
}

std::vector<Isa> available_isas() {
  std::vector<Isa> out{Isa::scalar};
#if ORTHOPD_X86_KERNELS
  const auto cpu = xsimd::available_architectures();
  if (cpu.sse2) out.push_back(Isa::sse2);
  if (cpu.avx2) out.push_back(Isa::avx2);
  // The AVX-512 build also uses DQ and BW (8-lane mask instructions): every AVX-512 CPU
  // since Skylake-SP has them.
  if (cpu.avx512f && cpu.avx512dq && cpu.avx512bw) out.push_back(Isa::avx512);
#endif
  return out;
}

Isa best_isa() { return available_isas().back(); }

std::size_t l2_cache_bytes() {
  const long bytes = ::sysconf(_SC_LEVEL2_CACHE_SIZE);
  return bytes > 0 ? std::size_t(bytes) : std::size_t(1) << 20;
}

bool isa_available(Isa isa) {
  const std::vector<Isa> all = available_isas();
  return std::find(all.begin(), all.end(), isa) != all.end();
}

Isa parse_isa(const std::string& name) {
  if (name == "auto") return best_isa();
  std::string choices = "auto";
  for (Isa isa : available_isas()) {
    choices += std::string(", ") + to_string(isa);
    if (name == to_string(isa)) return isa;
  }
  for (Isa isa : {Isa::sse2, Isa::avx2, Isa::avx512}) {
    if (name == to_string(isa)) {
      throw InputError("kernel '" + name + "' is not available on this CPU or build; choose one of " + choices);
    }
  }
  throw InputError("unknown kernel '" + name + "'; choose one of " + choices);
}

}  // namespace orthopd
