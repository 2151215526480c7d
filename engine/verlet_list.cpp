#include "verlet_list.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "max_displacement.hpp"
#include "model/contacts.hpp"
#include "model/walls.hpp"
#include "nonfinite.hpp"

namespace grains {

void VerletList::build(State& st, const Exec& ex) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = st.size();
    const Box& box = st.box;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = st.xr[i] + st.ux[i], y = st.yr[i] + st.uy[i];
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(st.vx[i]) ||
            !std::isfinite(st.vy[i]))
            throw NonFiniteState("grain " + std::to_string(i) +
                                 " has a non-finite position or "
                                 "velocity");
        // Keep positions inside the cell so one image shift suffices in the force loop; with
        // absolute positions the shift goes to the displacement and the reference stays zero.
        if (st.absolute_positions && (st.xr[i] != 0.0 || st.yr[i] != 0.0))
            throw std::logic_error("grain " + std::to_string(i) +
                                   " has a reference position while positions are absolute");
        double& wx = st.absolute_positions ? st.ux[i] : st.xr[i];
        double& wy = st.absolute_positions ? st.uy[i] : st.yr[i];
        if (box.periodic_x)
            wx -= box.Lx * std::floor(x / box.Lx);
        if (box.periodic_y)
            wy -= box.Ly * std::floor(y / box.Ly);
    }
    double dmax = 0.0;
    for (double d : st.diameter)
        dmax = std::max(dmax, d);
    uniform_diameter_ = n > 0 && std::all_of(st.diameter.begin(), st.diameter.end(),
                                             [&](double d) { return d == st.diameter[0]; })
                            ? st.diameter[0]
                            : 0.0;
    const double range = dmax + skin_;
    grid_.build(
        box, range, n, [&](std::size_t i) { return st.xr[i] + st.ux[i]; },
        [&](std::size_t i) { return st.yr[i] + st.uy[i]; });

    // Sites of one rigid body never interact (no body layer: every grain is its own body).
    const std::uint32_t* body = st.bodies.body_of.empty() ? nullptr : st.bodies.body_of.data();
    auto fill_row = [&](std::size_t i, std::size_t cap) {
        std::size_t c = 0;
        const double xi = st.xr[i] + st.ux[i], yi = st.yr[i] + st.uy[i];
        grid_.for_each_candidate(i, [&](std::uint32_t j) {
            if (j == i || (body && body[j] == body[i]))
                return;
            const double dx = box.image_dx(xi - (st.xr[j] + st.ux[j]));
            const double dy = box.image_dy(yi - (st.yr[j] + st.uy[j]));
            const double rc = 0.5 * (st.diameter[i] + st.diameter[j]) + skin_;
            if (dx * dx + dy * dy < rc * rc) {
                if (c < cap)
                    nbr_[c * n + i] = j;
                ++c;
            }
        });
        return c;
    };
    // With absolute positions (thermal scenes) each row is listed in index order, so that in a
    // crystal the k-th neighbours of consecutive grains are mostly consecutive grains, which the
    // SIMD loop loads without a gather. Scenes with a reference keep the order the cells give
    // (their force sums, and so their results, are unchanged).
    const bool sorted_rows = st.absolute_positions;
    auto sort_row = [&](std::size_t i, std::size_t c) {
        for (std::size_t a = 1; a < c; ++a) { // rows are short: insertion sort
            const std::uint32_t v = nbr_[a * n + i];
            std::size_t b = a;
            for (; b > 0 && nbr_[(b - 1) * n + i] > v; --b)
                nbr_[b * n + i] = nbr_[(b - 1) * n + i];
            nbr_[b * n + i] = v;
        }
    };
    if (stride_ == 0)
        stride_ = 8;
    n_ = n;
    count_.resize(n);
    for (;;) {
        nbr_.resize(n * stride_);
        std::vector<std::size_t>& chunk_need = chunk_need_;
        chunk_need.assign(ex.n_chunks(n), 0);
        ex.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t c) {
            std::size_t need = 0;
            for (std::size_t i = b; i < e; ++i) {
                const std::size_t k = fill_row(i, stride_);
                count_[i] = static_cast<std::uint32_t>(std::min(k, stride_));
                need = std::max(need, k);
                if (sorted_rows && k <= stride_)
                    sort_row(i, count_[i]);
                for (std::size_t q = count_[i]; q < stride_; ++q) // pad with the grain itself
                    nbr_[q * n + i] = static_cast<std::uint32_t>(i);
            }
            chunk_need[c] = need;
        });
        const std::size_t need =
            chunk_need.empty() ? 0 : *std::max_element(chunk_need.begin(), chunk_need.end());
        if (need <= stride_)
            break;
        stride_ = need + 4; // grow and redo: rows are rewritten in the same order
    }
    block_max_.assign((n + block - 1) / block, 0);
    for (std::size_t i = 0; i < n; ++i)
        block_max_[i / block] = std::max(block_max_[i / block], count_[i]);
    // A grain moves at most skin/2 before the next build, so one that is farther than that
    // from touching a wall now cannot touch it before then (the slack covers the roundings of
    // y and of Ly - y). A block of such grains needs no wall test on any step until then.
    wall_blocks_.clear();
    if (box.has_walls()) {
        wall_blocks_.assign(block_max_.size(), 0);
        const double reach = skin_ * (1.0 + 1e-9) + 1e-12 * (std::abs(box.Ly) + 1.0);
        for (std::size_t i = 0; i < n; ++i) {
            if (touches_a_wall(box.Ly, st.yr[i] + st.uy[i], st.diameter[i] + reach))
                wall_blocks_[i / block] = 1;
        }
        walls_Ly_ = box.Ly;
    }
    runs_.clear();
    if (!sorted_rows) {
        runs_.shrink_to_fit(); // only the SIMD loop for absolute positions reads it
    } else {
        const std::size_t groups = (n + 7) / 8;
        runs_.assign(stride_ * groups, no_run);
        for (std::size_t k = 0; k < stride_; ++k)
            for (std::size_t g = 0; g < n / 8; ++g) { // whole groups only
                const std::uint32_t* c = &nbr_[k * n + 8 * g];
                bool run = true;
                for (std::uint32_t l = 1; l < 8; ++l)
                    run = run && c[l] == c[0] + l;
                if (run)
                    runs_[k * groups + g] = c[0];
            }
    }
    ux_build_ = st.ux;
    uy_build_ = st.uy;
    build_scale_ = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        build_scale_ = std::max({build_scale_, std::abs(st.ux[i]), std::abs(st.uy[i])});
    valid_ = true;
    ++builds_;
    build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double VerletList::max_displacement2(const State& st, const Exec& ex) const {
    const std::size_t n = st.size();
    std::vector<double>& cm = chunk_max_;
    cm.assign(ex.n_chunks(n), 0.0);
    ex.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t c) {
        MaxDisplacement2 m;
        for (std::size_t i = b; i < e; ++i) {
            const double dx = st.ux[i] - ux_build_[i], dy = st.uy[i] - uy_build_[i];
            m.add(dx * dx + dy * dy);
        }
        cm[c] = m.value();
    });
    double m = 0.0;
    for (double v : cm)
        m = std::max(m, v);
    return m;
}

std::pair<long, long> VerletList::find_missed_contact(const State& st) const {
    const std::vector<std::uint32_t>& body = st.bodies.body_of;
    return first_unlisted_pair_contact(st.snapshot(), [&](std::size_t i, std::size_t j) {
        if (!body.empty() && body[i] == body[j])
            return true; // excluded, not missed
        for (std::size_t k = 0; k < count_[i]; ++k)
            if (neighbour(i, k) == j)
                return true;
        return false;
    });
}

std::size_t VerletList::bytes() const {
    return (nbr_.capacity() + count_.capacity() + block_max_.capacity() + runs_.capacity()) *
               sizeof(std::uint32_t) +
           (ux_build_.capacity() + uy_build_.capacity()) * sizeof(double) +
           wall_blocks_.capacity() + grid_.bytes();
}

} // namespace grains
