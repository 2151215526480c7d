#pragma once
// The pair and wall force loop, specialised at compile time on what the scene has: walls or not,
// which directions are periodic, and whether this step also accumulates energy, virial and contact
// counts (GROMACS-style force-only vs force+energy kernels).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "exec.hpp"
#include "model/pair_law.hpp"
#include "model/walls.hpp"
#include "neighbour_pass_avx512.hpp"
#include "state.hpp"
#include "verlet_kicks.hpp"
#include "verlet_list.hpp"

namespace grains {

struct ForceTotals {
    double energy = 0.0;
    double virial_pairs = 0.0; // sum over pair contacts of f . r
    double virial_walls = 0.0; // sum over wall contacts of F d (d: distance to the wall)
    std::size_t pair_contacts = 0;
    std::size_t wall_contacts = 0;
};

// The velocity update a step can hand to the force pass: the closing kick(dt/2) damp(dt/2) of
// this step and the opening damp(dt/2) kick(dt/2) of the next, applied to each block as soon as
// its forces are known (the same operations in the same order as the opening pass would apply
// them), so the next opening pass only drifts. For a method that moves every grain. Such a step
// does not store the forces (32 bytes a grain of traffic): only the opening pass would read
// them, and the last step of a run, which keeps them, takes no StepKick.
struct StepKick {
    double hdt = 0.0;
    const double* inv_mass = nullptr;
    const double* damp_half = nullptr; // nullptr: no damping
    double* vx = nullptr;
    double* vy = nullptr;
    // Where every grain has the same mass: that 1/m and damping factor, so the kick reads
    // neither array (inv_mass[i] == one_inv_mass exactly: the same bits).
    bool one_mass = false;
    double one_inv_mass = 0.0, one_damp_half = 1.0;
};

// The kicks of grains [b, e) from their forces fx[0 .. e - b) (the block's, not stored).
template <bool Damp, bool OneMass>
inline void kick_range(const StepKick& k, std::size_t b, std::size_t e, const double* __restrict fx,
                       const double* __restrict fy) {
    const double hdt = k.hdt;
    const double* __restrict im = OneMass ? nullptr : k.inv_mass + b;
    const double* __restrict dh = Damp && !OneMass ? k.damp_half + b : nullptr;
    double* __restrict vx = k.vx + b;
    double* __restrict vy = k.vy + b;
    for (std::size_t l = 0; l < e - b; ++l) {
        const double iml = OneMass ? k.one_inv_mass : im[l];
        const double ax = hdt * iml * fx[l], ay = hdt * iml * fy[l];
        const double d = Damp ? (OneMass ? k.one_damp_half : dh[l]) : 1.0;
        vx[l] = open_half<Damp>(close_half<Damp>(vx[l], ax, d), ax, d);
        vy[l] = open_half<Damp>(close_half<Damp>(vy[l], ay, d), ay, d);
    }
}

inline void kick_block(const StepKick& k, std::size_t b, std::size_t e, const double* fx,
                       const double* fy) {
    if (k.one_mass) {
        if (k.damp_half)
            kick_range<true, true>(k, b, e, fx, fy);
        else
            kick_range<false, true>(k, b, e, fx, fy);
    } else if (k.damp_half) {
        kick_range<true, false>(k, b, e, fx, fy);
    } else {
        kick_range<false, false>(k, b, e, fx, fy);
    }
}

struct KernelScratch {
    std::vector<ForceTotals> chunk; // per-chunk partial sums, reduced in chunk order
    bool simd_ran = false;          // set (by the first chunk) when the AVX-512 pass ran
};

// What a scene lets the force loop leave out, chosen per call from the state and the list:
// the reference positions when positions are absolute, the diameters when all are equal. Each
// leaves the arithmetic as it is (0 + u, (d + d) / 2 = d), so every variant gives the bits the
// general loop gives.
struct KernelVariant {
    bool absolute = false;
    bool uniform = false;
};

// One neighbour of each of m grains (SIMD over grains). Padding entries are the grain itself
// (r = 0) and are masked out. A free function on raw pointers so the loop vectorises.
template <class Law, bool PeriodicX, bool PeriodicY, bool Energy, bool Absolute, bool Uniform>
inline void neighbour_pass(const Law law, std::size_t m, const std::uint32_t* __restrict col,
                           const double* __restrict xr_blk, const double* __restrict yr_blk,
                           const double* __restrict ux_blk, const double* __restrict uy_blk,
                           const double* __restrict d_blk, const double* __restrict xr,
                           const double* __restrict yr, const double* __restrict ux,
                           const double* __restrict uy, const double* __restrict diam,
                           const double d_uniform, const double Lx, const double Ly,
                           double* __restrict fxl, double* __restrict fyl, double* __restrict el,
                           double* __restrict vl, std::uint32_t* __restrict cl) {
    const double hLx = 0.5 * Lx, hLy = 0.5 * Ly;
    for (std::size_t l = 0; l < m; ++l) {
        const std::uint32_t j = col[l];
        double dx, dy;
        if constexpr (Absolute) {
            dx = ux_blk[l] - ux[j];
            dy = uy_blk[l] - uy[j];
        } else { // reference and displacement differences apart: tiny displacements survive

            dx = (xr_blk[l] - xr[j]) + (ux_blk[l] - ux[j]);
            dy = (yr_blk[l] - yr[j]) + (uy_blk[l] - uy[j]);
        }
        if constexpr (PeriodicX)
            dx = dx > hLx ? dx - Lx : (dx < -hLx ? dx + Lx : dx);
        if constexpr (PeriodicY)
            dy = dy > hLy ? dy - Ly : (dy < -hLy ? dy + Ly : dy);
        double s;
        if constexpr (Uniform)
            s = d_uniform;
        else
            s = 0.5 * (d_blk[l] + diam[j]);
        const double r2 = dx * dx + dy * dy;
        const bool touch = r2 < s * s && r2 > 0.0;
        const double r = std::sqrt(touch ? r2 : s * s);
        const double f = law.force_divr(r, s);
        const double fdr = touch ? f : 0.0;
        fxl[l] += fdr * dx;
        fyl[l] += fdr * dy;
        if constexpr (Energy) {
            el[l] += touch ? 0.5 * law.energy(r, s) : 0.0;
            vl[l] += 0.5 * fdr * r2;
            cl[l] += touch ? 1u : 0u; // each pair seen twice, halved by the caller
        }
    }
}

template <class Law, bool Walls, bool PeriodicX, bool PeriodicY, bool Energy, bool Absolute,
          bool Uniform>
void evaluate_forces(State& st, const VerletList& list, const Law& law, const Exec& ex,
                     KernelScratch& scratch, ForceTotals* totals, const StepKick* kick) {
    const std::size_t n = st.size();
    const double Lx = st.box.Lx, Ly = st.box.Ly;
    const double* __restrict xr = st.xr.data();
    const double* __restrict yr = st.yr.data();
    const double* __restrict ux = st.ux.data();
    const double* __restrict uy = st.uy.data();
    const double* __restrict diam = st.diameter.data();
    const double d_uniform = list.uniform_diameter();
    const std::uint8_t* wall_blocks = Walls ? list.wall_blocks(st.box) : nullptr;
    double* __restrict fx = st.fx.data();
    double* __restrict fy = st.fy.data();
    if constexpr (Energy)
        scratch.chunk.assign(ex.n_chunks(n), ForceTotals{});

    constexpr std::size_t B = VerletList::block;
    ex.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t c) {
        ForceTotals acc;
        bool took_simd = false; // a local: a store through scratch would be reloaded per pass
        for (std::size_t bb = b; bb < e; bb += B) { // chunks are whole blocks
            const std::size_t m = std::min(B, e - bb);
            const std::uint32_t kmax = list.block_max(bb / B);
            alignas(64) double fxl[B] = {}, fyl[B] = {}, el[B] = {}, vl[B] = {};
            alignas(64) std::uint32_t cl[B] = {};
            const double* __restrict xr_blk = xr + bb;
            const double* __restrict yr_blk = yr + bb;
            const double* __restrict ux_blk = ux + bb;
            const double* __restrict uy_blk = uy + bb;
            const double* __restrict d_blk = diam + bb;
            for (std::uint32_t k = 0; k < kmax; ++k) {
                const std::uint32_t* __restrict col = list.column(k) + bb;
#if GRAINS_NEIGHBOUR_PASS_AVX512
                if constexpr (Law::has_simd_pass && Absolute && Uniform && !Energy) {
                    if (list.has_runs()) { // a list built while positions were absolute
                        took_simd = true;
                        neighbour_pass_avx512<PeriodicX, PeriodicY>(
                            NeighbourForceAvx512<Law>(law, d_uniform), d_uniform, m, col,
                            list.run_starts(k) + bb / 8, ux_blk, uy_blk, ux, uy, Lx, Ly, fxl, fyl);
                        continue;
                    }
                }
#endif
                neighbour_pass<Law, PeriodicX, PeriodicY, Energy, Absolute, Uniform>(
                    law, m, col, xr_blk, yr_blk, ux_blk, uy_blk, d_blk, xr, yr, ux, uy, diam,
                    d_uniform, Lx, Ly, fxl, fyl, el, vl, cl);
            }
            // Forces only: the wall forces go into fyl first, and only in a block where some
            // grain touches a wall (one vectorised pass of touches_a_wall, run only in blocks
            // the list found near a wall), so a wall no grain touches costs nothing per block.
            // With totals the energy and virial keep their order of summation, wall term then
            // pair term, grain by grain.
            if constexpr (Walls && !Energy) {
                bool touch = false;
                if (!wall_blocks || wall_blocks[bb / B])  // else no grain can reach a wall yet
                    for (std::size_t l = 0; l < m; ++l) { // one diameter: no diameter read
                        const double y = Absolute ? uy_blk[l] : yr_blk[l] + uy_blk[l];
                        touch |= touches_a_wall(Ly, y, Uniform ? d_uniform : d_blk[l]);
                    }
                if (touch)
                    for (std::size_t l = 0; l < m; ++l) {
                        const double di = d_blk[l];
                        for_each_wall_contact(
                            st.box, Absolute ? uy_blk[l] : yr_blk[l] + uy_blk[l], di,
                            [&](const WallContact& w) { fyl[l] += wall_ghost_force(law, w, di); });
                    }
            }
            for (std::size_t l = 0; l < m; ++l) {
                double fyi = fyl[l];
                if constexpr (Walls && Energy) {
                    const double di = d_blk[l];
                    for_each_wall_contact(st.box, Absolute ? uy_blk[l] : yr_blk[l] + uy_blk[l], di,
                                          [&](const WallContact& w) {
                                              fyi += wall_ghost_force(law, w, di);
                                              if constexpr (Energy) {
                                                  acc.energy += wall_ghost_energy(law, w, di);
                                                  acc.virial_walls += wall_ghost_virial(law, w, di);
                                                  ++acc.wall_contacts;
                                              }
                                          });
                }
                if (kick) { // nothing reads the forces before the step that keeps them
                    fyl[l] = fyi;
                } else {
                    fx[bb + l] = fxl[l];
                    fy[bb + l] = fyi;
                }
                if constexpr (Energy) {
                    acc.energy += el[l];
                    acc.virial_pairs += vl[l];
                    acc.pair_contacts += cl[l];
                }
            }
            if (kick) // from the block's forces, while its velocities are still in cache
                kick_block(*kick, bb, bb + m, fxl, fyl);
        }
        if constexpr (Energy)
            scratch.chunk[c] = acc;
        if (c == 0 && took_simd) // one chunk writes: no race
            scratch.simd_ran = true;
    });

    if constexpr (Energy) {
        ForceTotals t;
        for (const ForceTotals& a : scratch.chunk) {
            t.energy += a.energy;
            t.virial_pairs += a.virial_pairs;
            t.virial_walls += a.virial_walls;
            t.pair_contacts += a.pair_contacts;
            t.wall_contacts += a.wall_contacts;
        }
        t.pair_contacts /= 2;
        *totals = t;
    }
}

} // namespace grains
