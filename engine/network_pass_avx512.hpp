#pragma once
// The fixed network's forces for a device of up to 32 grains in AVX-512: the displacements
// live in eight registers and each pair's are picked out by permutes, where the portable loop
// gathers them from memory. The arithmetic is the portable loop's, the law's own force_divr
// evaluated on vectors in the same order without contraction, so the forces have the same bits.
#include <cstddef>
#include <cstdint>

#if defined(__AVX512F__)
#include <immintrin.h>
#define GRAINS_NETWORK_PASS_AVX512 1

namespace grains {

// Up to 32 doubles in four registers; pick(idx) gives v[idx] in each lane.
class RegisterTable32 {
  public:
    static constexpr std::size_t capacity = 32;

    RegisterTable32(const double* v, std::size_t n) {
        for (std::size_t k = 0; k < 4; ++k) { // lanes past n hold 0
            const std::size_t b = 8 * k, left = n > b ? n - b : 0;
            const __mmask8 m = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
            r_[k] = _mm512_maskz_loadu_pd(m, v + b);
        }
    }
    __m512d pick(__m512i idx) const {
        const __m512d lo = _mm512_permutex2var_pd(r_[0], idx, r_[1]); // index bits 0-3
        const __m512d hi = _mm512_permutex2var_pd(r_[2], idx, r_[3]);
        return _mm512_mask_blend_pd(_mm512_test_epi64_mask(idx, _mm512_set1_epi64(16)), lo, hi);
    }

  private:
    __m512d r_[4];
};

// The network's force on each of n <= 32 grains, summed in registers slot by slot: slot e of
// grain i is its e-th pair in pair order, seen from i (partner, separation and contact
// distance; the separation seen from the other end is exactly the negated one, so each term is
// exactly the +f or -f the pair gives). Each pair is evaluated from both ends, twice the square
// roots and divisions of one pass over the pairs, for no gathers, stores or reloads of pair
// forces: the sums are those of the per-grain loop, term for term. Padding slots have the
// grain itself as partner, separation (1, 0) and contact distance 1: a +0 term.
template <class Law>
inline void network_slot_forces_avx512(const Law law, std::size_t n, std::size_t n_pad,
                                       std::size_t deg, const std::uint64_t* __restrict partner,
                                       const double* __restrict dxr, const double* __restrict dyr,
                                       const double* __restrict s, const double* __restrict ux,
                                       const double* __restrict uy, double* __restrict fx,
                                       double* __restrict fy) {
    const RegisterTable32 tx(ux, n), ty(uy, n);
    for (std::size_t b = 0; b < n_pad; b += 8) {
        const __mmask8 live = n - b >= 8 ? __mmask8(0xFF) : __mmask8((1u << (n - b)) - 1u);
        const __m512d uxi = _mm512_maskz_loadu_pd(live, ux + b);
        const __m512d uyi = _mm512_maskz_loadu_pd(live, uy + b);
        __m512d ax = _mm512_setzero_pd(), ay = _mm512_setzero_pd();
        for (std::size_t k = b; k < deg * n_pad; k += n_pad) {
            const __m512i j = _mm512_loadu_si512(partner + k);
            const __m512d dx = _mm512_loadu_pd(dxr + k) + (uxi - tx.pick(j));
            const __m512d dy = _mm512_loadu_pd(dyr + k) + (uyi - ty.pick(j));
            const __m512d r = _mm512_maskz_sqrt_pd(0xFF, dx * dx + dy * dy);
            const __m512d f = law.force_divr(r, _mm512_loadu_pd(s + k));
            ax = ax + f * dx;
            ay = ay + f * dy;
        }
        _mm512_mask_storeu_pd(fx + b, live, ax);
        _mm512_mask_storeu_pd(fy + b, live, ay);
    }
}

} // namespace grains
#endif
