#pragma once
// The force loop's innermost pass for the commonest thermal scene (absolute positions, one
// diameter, forces only) in AVX-512: 1/r from the hardware reciprocal square root refined by
// two Newton steps replaces a square root and a division, which cost ten multiplies each and
// bound the portable loop. The force is the law's own, written through 1/r
// (NeighbourForceAvx512<Law>; a law with has_simd_pass and no form here does not compile).
#include <cstddef>
#include <cstdint>

#include "model/hertzian_spring.hpp"
#include "model/linear_spring.hpp"
#include "verlet_list.hpp"

#if defined(__AVX512F__) && defined(__AVX512VL__) // 256-bit masked index loads
#include <immintrin.h>
#define GRAINS_NEIGHBOUR_PASS_AVX512 1

namespace grains {

// f/r of eight pairs at one contact distance s, from 1/r and r^2, zero outside `touch`.
template <class Law> struct NeighbourForceAvx512;

// f/r = eps (s - r) / (s^2 r) = k (s / r - 1) with k = eps / s^2 (LinearSpring::stiffness).
template <> struct NeighbourForceAvx512<LinearSpring> {
    __m512d k, s, one;
    NeighbourForceAvx512(const LinearSpring& law, double s_)
        : k(_mm512_set1_pd(law.stiffness(s_, s_))), s(_mm512_set1_pd(s_)),
          one(_mm512_set1_pd(1.0)) {}
    __m512d divr(__m512d inv_r, __m512d, __mmask8 touch) const {
        return _mm512_maskz_mul_pd(touch, k, _mm512_fmsub_pd(s, inv_r, one));
    }
};

// f/r = (eps / s) d^(3/2) / r with d = 1 - r / s and r = r^2 (1/r): one square root a contact.
template <> struct NeighbourForceAvx512<HertzianSpring> {
    __m512d c, inv_s, one;
    NeighbourForceAvx512(const HertzianSpring& law, double s_)
        : c(_mm512_set1_pd(law.eps / s_)), inv_s(_mm512_set1_pd(1.0 / s_)),
          one(_mm512_set1_pd(1.0)) {}
    __m512d divr(__m512d inv_r, __m512d r2, __mmask8 touch) const {
        const __m512d d = _mm512_fnmadd_pd(_mm512_mul_pd(r2, inv_r), inv_s, one);
        const __m512d d32 = _mm512_mul_pd(d, sqrt_nonneg(d));
        return _mm512_maskz_mul_pd(touch, _mm512_mul_pd(c, d32), inv_r);
    }
};

// run_start: the list's run table for this column, from the block's first group.
template <bool PeriodicX, bool PeriodicY, class Force>
inline void neighbour_pass_avx512(const Force& force, const double s, std::size_t m,
                                  const std::uint32_t* __restrict col,
                                  const std::uint32_t* __restrict run_start,
                                  const double* __restrict x_blk, const double* __restrict y_blk,
                                  const double* __restrict x, const double* __restrict y,
                                  const double Lx, const double Ly, double* __restrict fxl,
                                  double* __restrict fyl) {
    const __m512d vLx = _mm512_set1_pd(Lx), vLy = _mm512_set1_pd(Ly);
    const __m512d hLx = _mm512_set1_pd(0.5 * Lx), hLy = _mm512_set1_pd(0.5 * Ly);
    const __m512d mhLx = _mm512_set1_pd(-0.5 * Lx), mhLy = _mm512_set1_pd(-0.5 * Ly);
    const __m512d vs2 = _mm512_set1_pd(s * s);
    const __m512d zero = _mm512_setzero_pd();
    const __m512d half = _mm512_set1_pd(0.5), three_halves = _mm512_set1_pd(1.5);
    for (std::size_t l = 0; l < m; l += 8) {
        const __mmask8 live = m - l >= 8 ? __mmask8(0xFF) : __mmask8((1u << (m - l)) - 1u);
        const __m512d xi = _mm512_maskz_loadu_pd(live, x_blk + l);
        const __m512d yi = _mm512_maskz_loadu_pd(live, y_blk + l);
        __m512d xj, yj;
        // Gathers bound this loop; in a crystal listed in index order the neighbours of eight
        // consecutive grains are often eight consecutive grains: two plain loads then serve, and
        // the column itself is not read (the list's run table says so).
        const std::uint32_t j0 = run_start[l / 8];
        if (j0 != VerletList::no_run) {
            xj = _mm512_loadu_pd(x + j0);
            yj = _mm512_loadu_pd(y + j0);
        } else { // lanes past the block keep xj = xi: r = 0, no contact
            const __m256i idx = _mm256_maskz_loadu_epi32(live, col + l);
            xj = _mm512_mask_i32gather_pd(xi, live, idx, x, 8);
            yj = _mm512_mask_i32gather_pd(yi, live, idx, y, 8);
        }
        __m512d dx = _mm512_sub_pd(xi, xj), dy = _mm512_sub_pd(yi, yj);
        if constexpr (PeriodicX) {
            dx = _mm512_mask_sub_pd(dx, _mm512_cmp_pd_mask(dx, hLx, _CMP_GT_OQ), dx, vLx);
            dx = _mm512_mask_add_pd(dx, _mm512_cmp_pd_mask(dx, mhLx, _CMP_LT_OQ), dx, vLx);
        }
        if constexpr (PeriodicY) {
            dy = _mm512_mask_sub_pd(dy, _mm512_cmp_pd_mask(dy, hLy, _CMP_GT_OQ), dy, vLy);
            dy = _mm512_mask_add_pd(dy, _mm512_cmp_pd_mask(dy, mhLy, _CMP_LT_OQ), dy, vLy);
        }
        const __m512d r2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
        const __mmask8 touch =
            _mm512_cmp_pd_mask(r2, vs2, _CMP_LT_OQ) & _mm512_cmp_pd_mask(r2, zero, _CMP_GT_OQ);
        if (touch == 0)
            continue;
        __m512d inv_r = _mm512_maskz_rsqrt14_pd(touch, r2); // relative error below 2^-14
        const __m512d hr2 = _mm512_mul_pd(half, r2);
        for (int it = 0; it < 2; ++it) // Newton: 2^-28, then the last bits
            inv_r = _mm512_mul_pd(inv_r,
                                  _mm512_fnmadd_pd(hr2, _mm512_mul_pd(inv_r, inv_r), three_halves));
        const __m512d fdr = force.divr(inv_r, r2, touch);
        _mm512_store_pd(fxl + l, _mm512_fmadd_pd(fdr, dx, _mm512_load_pd(fxl + l)));
        _mm512_store_pd(fyl + l, _mm512_fmadd_pd(fdr, dy, _mm512_load_pd(fyl + l)));
    }
}

} // namespace grains
#endif
