// The AVX2 build of the kernels (compiled with -mavx2, without FMA; chosen at run time).
#if ORTHOPD_X86_KERNELS
#include <immintrin.h>

#include "kernels/simd_forces.hpp"
#include "kernels/simd_forces_single.hpp"

namespace orthopd::kernels {

template <>
struct Lanes<xsimd::avx2> {
  using B = xsimd::batch<double, xsimd::avx2>;
  using M = xsimd::batch_bool<double, xsimd::avx2>;
  static B gather(const double* base, const std::int32_t* idx) {
    return _mm256_set_pd(base[idx[3]], base[idx[2]], base[idx[1]], base[idx[0]]);
  }
  static M mask(unsigned bits) {
    const __m256i lane_bit = _mm256_setr_epi64x(1, 2, 4, 8);
    const __m256i set = _mm256_and_si256(_mm256_set1_epi64x(bits), lane_bit);
    return M(_mm256_castsi256_pd(_mm256_cmpeq_epi64(set, lane_bit)));
  }
  static unsigned bits(const M& m) { return unsigned(_mm256_movemask_pd(__m256d(m))); }
};

template <>
struct SingleLanes<xsimd::avx2> {
  using F = xsimd::batch<float, xsimd::avx2>;
  using B = xsimd::batch<double, xsimd::avx2>;
  using M = xsimd::batch_bool<float, xsimd::avx2>;
  static M mask(unsigned bits) {
    const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    const __m256i set = _mm256_and_si256(_mm256_set1_epi32(int(bits)), lane_bit);
    return M(_mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane_bit)));
  }
  static M intact(const std::uint8_t* flags0, const std::uint8_t*, std::size_t g) {
    return mask(intact_bits<xsimd::avx2>(flags0, g));
  }
  static unsigned bits(const M& m) { return unsigned(_mm256_movemask_ps(__m256(m))); }
  static B low(const F& x) { return _mm256_cvtps_pd(_mm256_castps256_ps128(x)); }
  static B high(const F& x) { return _mm256_cvtps_pd(_mm256_extractf128_ps(x, 1)); }
};

std::int64_t forces_single_avx2(const ForceArgs& a) { return simd_single_forces<xsimd::avx2>(a); }
std::int64_t forces_avx2(const ForceArgs& a) { return simd_forces<xsimd::avx2>(a); }
void damage_avx2(const DamageArgs& a) { simd_damage<xsimd::avx2>(a); }

}  // namespace orthopd::kernels
#endif
