// The AVX-512 build of the kernels (compiled with -mavx512f, chosen at run time).
#if ORTHOPD_X86_KERNELS
#include <immintrin.h>

#include "kernels/simd_forces.hpp"
#include "kernels/simd_forces_single.hpp"

namespace orthopd::kernels {

template <>
struct Lanes<xsimd::avx512f> {
  using B = xsimd::batch<double, xsimd::avx512f>;
  using M = xsimd::batch_bool<double, xsimd::avx512f>;
  static B gather(const double* base, const std::int32_t* idx) {
    return _mm512_set_pd(base[idx[7]], base[idx[6]], base[idx[5]], base[idx[4]], base[idx[3]], base[idx[2]],
                         base[idx[1]], base[idx[0]]);
  }
  static M mask(unsigned bits) { return M(__mmask8(bits)); }
  static unsigned bits(const M& m) { return unsigned(__mmask8(m)); }
};

template <>
struct SingleLanes<xsimd::avx512f> {
  using F = xsimd::batch<float, xsimd::avx512f>;
  using B = xsimd::batch<double, xsimd::avx512f>;
  using M = xsimd::batch_bool<float, xsimd::avx512f>;
  // The two tiles' intact bytes as the 16 lanes' mask: two byte masks and an unpack.
  static M intact(const std::uint8_t* flags0, const std::uint8_t* flags1, std::size_t) {
    return M(_mm512_kunpackb(__mmask16(_cvtu32_mask8(*flags1)), __mmask16(_cvtu32_mask8(*flags0))));
  }
  static unsigned bits(const M& m) { return unsigned(__mmask16(m)); }
  static B low(const F& x) { return _mm512_cvtps_pd(_mm512_castps512_ps256(x)); }
  static B high(const F& x) { return _mm512_cvtps_pd(_mm512_extractf32x8_ps(x, 1)); }
  static F join(const float* low, const float* high) {
    return _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(low)), _mm256_loadu_ps(high), 1);
  }
};

std::int64_t forces_single_avx512(const ForceArgs& a) { return simd_single_forces<xsimd::avx512f>(a); }
std::int64_t forces_avx512(const ForceArgs& a) { return simd_forces<xsimd::avx512f>(a); }
void damage_avx512(const DamageArgs& a) { simd_damage<xsimd::avx512f>(a); }

}  // namespace orthopd::kernels
#endif
