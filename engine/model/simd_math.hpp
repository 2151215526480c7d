#pragma once
// The functions a law's evaluator needs beyond + - * /, on a double and on an AVX-512 vector of
// eight: one template body then serves the scalar loops and the SIMD passes with the same
// roundings (the square root is correctly rounded in both).
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace grains {

// sqrt(max(d, 0)): 0 for a negative, -0 or NaN d (a pair at or past touching).
inline double sqrt_nonneg(double d) {
    return std::sqrt(d > 0.0 ? d : 0.0);
}

#if defined(__AVX512F__)
// max gives its second operand, +0, for a NaN or a zero of either sign: as the double's. The
// zero-masked forms: GCC 12 warns of the plain ones' undefined pass-through vector.
inline __m512d sqrt_nonneg(__m512d d) {
    return _mm512_maskz_sqrt_pd(0xFF, _mm512_maskz_max_pd(0xFF, d, _mm512_setzero_pd()));
}
#endif

} // namespace grains
