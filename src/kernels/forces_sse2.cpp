// The SSE2 build of the kernels (the x86-64 baseline: two lanes, no gather instruction).
#if ORTHOPD_X86_KERNELS
#include <emmintrin.h>

#include "kernels/simd_forces.hpp"
#include "kernels/simd_forces_single.hpp"

namespace orthopd::kernels {

template <>
struct Lanes<xsimd::sse2> {
  using B = xsimd::batch<double, xsimd::sse2>;
  using M = xsimd::batch_bool<double, xsimd::sse2>;
  static B gather(const double* base, const std::int32_t* idx) { return _mm_set_pd(base[idx[1]], base[idx[0]]); }
  static M mask(unsigned bits) {
    const __m128i lane_bit = _mm_set_epi32(0, 2, 0, 1);
    const __m128i set = _mm_and_si128(_mm_set1_epi32(int(bits)), lane_bit);
    // 32-bit compare, then copy each lane's low half over its high half.
    const __m128i low = _mm_cmpeq_epi32(set, lane_bit);
    return M(_mm_castsi128_pd(_mm_shuffle_epi32(low, _MM_SHUFFLE(2, 2, 0, 0))));
  }
  static unsigned bits(const M& m) { return unsigned(_mm_movemask_pd(__m128d(m))); }
};

template <>
struct SingleLanes<xsimd::sse2> {
  using F = xsimd::batch<float, xsimd::sse2>;
  using B = xsimd::batch<double, xsimd::sse2>;
  using M = xsimd::batch_bool<float, xsimd::sse2>;
  static M mask(unsigned bits) {
    const __m128i lane_bit = _mm_setr_epi32(1, 2, 4, 8);
    const __m128i set = _mm_and_si128(_mm_set1_epi32(int(bits)), lane_bit);
    return M(_mm_castsi128_ps(_mm_cmpeq_epi32(set, lane_bit)));
  }
  static M intact(const std::uint8_t* flags0, const std::uint8_t*, std::size_t g) {
    return mask(intact_bits<xsimd::sse2>(flags0, g));
  }
  static unsigned bits(const M& m) { return unsigned(_mm_movemask_ps(__m128(m))); }
  static B low(const F& x) { return _mm_cvtps_pd(x); }
  static B high(const F& x) { return _mm_cvtps_pd(_mm_movehl_ps(x, x)); }
};

std::int64_t forces_single_sse2(const ForceArgs& a) { return simd_single_forces<xsimd::sse2>(a); }
std::int64_t forces_sse2(const ForceArgs& a) { return simd_forces<xsimd::sse2>(a); }
void damage_sse2(const DamageArgs& a) { simd_damage<xsimd::sse2>(a); }

}  // namespace orthopd::kernels
#endif
