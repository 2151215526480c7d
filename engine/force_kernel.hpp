#pragma once
// The pair and wall force loop, specialised at compile time on what the scene has (SPEC section
// 5): walls or not, which directions are periodic, and whether this step also accumulates
// energy, virial and contact counts (GROMACS-style force-only vs force+energy kernels).
#include <cmath>
#include <cstddef>
#include <vector>

#include "model/walls.hpp"
#include "parallel.hpp"
#include "state.hpp"
#include "verlet_list.hpp"

namespace grains {

struct ForceTotals {
    double energy = 0.0;
    double virial_pairs = 0.0; // sum over pair contacts of f . r
    double virial_walls = 0.0; // sum over wall contacts of f . r with r = 2d
    std::size_t pair_contacts = 0;
    std::size_t wall_contacts = 0;
};

struct KernelScratch {
    std::vector<ForceTotals> chunk; // per-chunk partial sums, reduced in chunk order
};

template <class Law, bool Walls, bool PeriodicX, bool PeriodicY, bool Energy>
void evaluate_forces(State& st, const VerletList& list, const Law& law, const Exec& ex,
                    KernelScratch& scratch, ForceTotals* totals) {
    const std::size_t n = st.size();
    const double Lx = st.box.Lx, Ly = st.box.Ly, hLx = 0.5 * Lx, hLy = 0.5 * Ly;
    const double* __restrict xr = st.xr.data();
    const double* __restrict yr = st.yr.data();
    const double* __restrict ux = st.ux.data();
    const double* __restrict uy = st.uy.data();
    const double* __restrict diam = st.diameter.data();
    double* __restrict fx = st.fx.data();
    double* __restrict fy = st.fy.data();
    if constexpr (Energy)
        scratch.chunk.assign(ex.n_chunks(n), ForceTotals{});

    ex.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t c) {
        ForceTotals acc;
        for (std::size_t i = b; i < e; ++i) {
            const double xi = xr[i], yi = yr[i], uxi = ux[i], uyi = uy[i], di = diam[i];
            double fxi = 0.0, fyi = 0.0;
            const std::uint32_t* nb = list.row(i);
            const std::uint32_t cnt = list.count(i);
            for (std::uint32_t k = 0; k < cnt; ++k) {
                const std::uint32_t j = nb[k];
                // Reference and displacement differences kept apart: tiny displacements survive.
                double dx = (xi - xr[j]) + (uxi - ux[j]);
                double dy = (yi - yr[j]) + (uyi - uy[j]);
                if constexpr (PeriodicX)
                    dx = dx > hLx ? dx - Lx : (dx < -hLx ? dx + Lx : dx);
                if constexpr (PeriodicY)
                    dy = dy > hLy ? dy - Ly : (dy < -hLy ? dy + Ly : dy);
                const double s = 0.5 * (di + diam[j]);
                const double r2 = dx * dx + dy * dy;
                if (r2 < s * s) {
                    const double r = std::sqrt(r2);
                    const double fdr = law.force_divr(r, s);
                    fxi += fdr * dx;
                    fyi += fdr * dy;
                    if constexpr (Energy) {
                        acc.energy += 0.5 * law.energy(r, s);
                        acc.virial_pairs += 0.5 * fdr * r2;
                        ++acc.pair_contacts; // counted twice, halved below
                    }
                }
            }
            if constexpr (Walls) {
                const double y = yi + uyi;
                const Box& box = st.box;
                for_each_wall_contact(box, y, di, [&](const WallContact& w) {
                    fyi += wall_ghost_force(law, w, di);
                    if constexpr (Energy) {
                        acc.energy += wall_ghost_energy(law, w, di);
                        acc.virial_walls += wall_ghost_virial(law, w, di);
                        ++acc.wall_contacts;
                    }
                });
            }
            fx[i] = fxi;
            fy[i] = fyi;
        }
        if constexpr (Energy)
            scratch.chunk[c] = acc;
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
