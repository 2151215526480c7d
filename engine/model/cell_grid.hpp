#pragma once
// Serial cell grid (counting sort of grains into square-ish cells of side >= a given length).
// Shared by the engine's Verlet-list build and the analysis layer's contact search; free of
// threading. Correct across periodic boundaries and for fewer than 3 cells per side (neighbour
// cells are de-duplicated).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"

namespace grains {

class CellGrid {
  public:
    // The minimum-image convention needs every periodic side to exceed twice the search length.
    static void check_box(const Box& box, double min_side) {
        if (box.periodic_x && box.Lx < 2.0 * min_side)
            throw std::invalid_argument("box Lx = " + std::to_string(box.Lx) +
                                        " is below twice the interaction range " +
                                        std::to_string(min_side));
        if (box.periodic_y && box.Ly < 2.0 * min_side)
            throw std::invalid_argument("box Ly = " + std::to_string(box.Ly) +
                                        " is below twice the interaction range " +
                                        std::to_string(min_side));
    }

    template <class PosX, class PosY>
    void build(const Box& box, double min_side, std::size_t n, PosX&& px, PosY&& py) {
        check_box(box, min_side);
        box_ = box;
        ncx_ = std::max(1, static_cast<int>(std::floor(box.Lx / min_side)));
        ncy_ = std::max(1, static_cast<int>(std::floor(box.Ly / min_side)));
        inv_wx_ = ncx_ / box.Lx;
        inv_wy_ = ncy_ / box.Ly;
        const std::size_t ncell = static_cast<std::size_t>(ncx_) * ncy_;
        start_.assign(ncell + 1, 0);
        cell_of_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            cell_of_[i] = cell_index(px(i), py(i));
            ++start_[cell_of_[i] + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c)
            start_[c + 1] += start_[c];
        members_.resize(n);
        fill_.assign(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            members_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }

    int ncx() const { return ncx_; }
    int ncy() const { return ncy_; }
    std::uint32_t cell_of(std::size_t i) const { return cell_of_[i]; }

    // Calls f(j) for every grain j in the cells around grain i's cell (i itself included).
    template <class F> void for_each_candidate(std::size_t i, F&& f) const {
        const int c = static_cast<int>(cell_of_[i]);
        const int cx = c % ncx_, cy = c / ncx_;
        int cells[9];
        int nc = 0;
        for (int oy = -1; oy <= 1; ++oy) {
            int yy = cy + oy;
            if (box_.periodic_y)
                yy = (yy + ncy_) % ncy_;
            else if (yy < 0 || yy >= ncy_)
                continue;
            for (int ox = -1; ox <= 1; ++ox) {
                int xx = cx + ox;
                if (box_.periodic_x)
                    xx = (xx + ncx_) % ncx_;
                else if (xx < 0 || xx >= ncx_)
                    continue;
                const int id = yy * ncx_ + xx;
                if (std::find(cells, cells + nc, id) == cells + nc)
                    cells[nc++] = id;
            }
        }
        for (int a = 1; a < nc; ++a) // fixed visiting order (insertion sort of <= 9 cells)
            for (int b = a; b > 0 && cells[b - 1] > cells[b]; --b)
                std::swap(cells[b - 1], cells[b]);
        for (int k = 0; k < nc; ++k)
            for (std::uint32_t m = start_[cells[k]]; m < start_[cells[k] + 1]; ++m)
                f(members_[m]);
    }

    std::size_t bytes() const {
        return start_.capacity() * sizeof(std::uint32_t) * 2 +
               (cell_of_.capacity() + members_.capacity()) * sizeof(std::uint32_t);
    }

  private:
    std::uint32_t cell_index(double x, double y) const {
        int cx = static_cast<int>(std::floor(box_.wrap_x(x) * inv_wx_));
        int cy = static_cast<int>(std::floor(box_.wrap_y(y) * inv_wy_));
        cx = std::clamp(cx, 0, ncx_ - 1); // walls: grains may overlap a wall slightly
        cy = std::clamp(cy, 0, ncy_ - 1);
        return static_cast<std::uint32_t>(cy * ncx_ + cx);
    }

    Box box_;
    int ncx_ = 1, ncy_ = 1;
    double inv_wx_ = 1.0, inv_wy_ = 1.0;
    std::vector<std::uint32_t> start_, fill_, cell_of_, members_;
};

} // namespace grains
