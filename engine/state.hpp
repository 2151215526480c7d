#pragma once
// Structure-of-arrays state. Positions are reference + displacement: the
// reference (the relaxed packing) is fixed, the displacement u is integrated, so displacements
// of 1e-12 keep full precision instead of being lost in the rounding of absolute coordinates.
// A scene that never resolves such displacements (thermal, crystallisation) may keep absolute
// positions instead: the reference is then zero and u is the position, so the force loop reads
// half as many coordinates (everything that adds reference and displacement still works).
#include <cstddef>
#include <vector>

#include "aligned_vector.hpp"
#include "model/box.hpp"
#include "model/snapshot.hpp"
#include "rigid_bodies.hpp"

namespace grains {

struct State {
    Box box;
    double eps = 1.0;
    AlignedVector<double> xr, yr; // reference positions
    AlignedVector<double> ux, uy; // displacement from the reference
    AlignedVector<double> vx, vy;
    AlignedVector<double> fx, fy;
    AlignedVector<double> inv_mass;
    std::vector<double> diameter;
    Ports ports;
    RigidBodies bodies; // empty for a scene of plain disks
    // Positions held in ux, uy with xr = yr = 0 (see above); set by use_absolute_positions().
    bool absolute_positions = false;

    std::size_t size() const { return xr.size(); }

    // The heaviest grain's mass (0 without grains): its m / b is the slowest damping time.
    double heaviest_mass() const {
        double m = 0.0;
        for (const double w : inv_mass)
            m = w > 0.0 && 1.0 / w > m ? 1.0 / w : m;
        return m;
    }

    // Reference folded into the displacement (one rounding per coordinate), reference zeroed.
    void use_absolute_positions() {
        if (absolute_positions)
            return;
        for (std::size_t i = 0; i < size(); ++i) {
            ux[i] += xr[i];
            uy[i] += yr[i];
            xr[i] = yr[i] = 0.0;
        }
        absolute_positions = true;
    }
    // Back to reference + displacement: the current positions become the reference (exact).
    void use_reference_positions() {
        if (!absolute_positions)
            return;
        xr.swap(ux);
        yr.swap(uy);
        absolute_positions = false;
    }

    static State from_snapshot(const Snapshot& s) {
        State st;
        st.box = s.box;
        st.eps = s.eps;
        st.xr.assign(s.x.begin(), s.x.end());
        st.yr.assign(s.y.begin(), s.y.end());
        const std::size_t n = s.size();
        st.ux.assign(s.ux.begin(), s.ux.end());
        st.uy.assign(s.uy.begin(), s.uy.end());
        st.ux.resize(n, 0.0); // an empty displacement means zero
        st.uy.resize(n, 0.0);
        st.vx.assign(n, 0.0);
        st.vy.assign(n, 0.0);
        st.fx.assign(n, 0.0);
        st.fy.assign(n, 0.0);
        st.inv_mass.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            st.inv_mass[i] = 1.0 / s.mass[i];
        st.diameter = s.diameter;
        st.ports = s.ports;
        return st;
    }

    // With absolute positions the snapshot holds them as its reference, with zero displacement.
    Snapshot snapshot() const {
        Snapshot s;
        s.box = box;
        s.eps = eps;
        const auto to_vector = [](const auto& v) {
            return std::vector<double>(v.begin(), v.end());
        };
        s.x = to_vector(absolute_positions ? ux : xr);
        s.y = to_vector(absolute_positions ? uy : yr);
        s.ux = to_vector(absolute_positions ? xr : ux);
        s.uy = to_vector(absolute_positions ? yr : uy);
        s.diameter = diameter;
        s.mass.resize(size());
        for (std::size_t i = 0; i < size(); ++i)
            s.mass[i] = 1.0 / inv_mass[i];
        s.ports = ports;
        return s;
    }

    // Fold the displacement into the reference: the current configuration becomes the new
    // relaxed packing from which later displacements are measured.
    void rebase() {
        absolute_positions = false;
        for (std::size_t i = 0; i < size(); ++i) {
            xr[i] = box.wrap_x(xr[i] + ux[i]);
            yr[i] = box.wrap_y(yr[i] + uy[i]);
            ux[i] = uy[i] = 0.0;
        }
    }

    std::size_t bytes() const {
        return sizeof(double) * (xr.capacity() + yr.capacity() + ux.capacity() + uy.capacity() +
                                 vx.capacity() + vy.capacity() + fx.capacity() + fy.capacity() +
                                 inv_mass.capacity() + diameter.capacity()) +
               bodies.bytes();
    }
};

} // namespace grains
