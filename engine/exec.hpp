#pragma once
// Loops over fixed-size chunks of grains. Chunk boundaries depend only on N, never on the thread
// count, so per-chunk partial sums reduced in chunk order are bit-identical for any thread count.
#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace grains {

struct Exec {
    int threads = 1;
    static constexpr std::size_t chunk = 2048;
    // Below this many grains a parallel loop costs more than it saves (tests lower it).
    std::size_t parallel_min = 4096;

    std::size_t n_chunks(std::size_t n) const { return (n + chunk - 1) / chunk; }

    // f(begin, end, chunk_id) over [0, n).
    template <class F> void for_chunks(std::size_t n, F&& f) const {
        const std::size_t nc = n_chunks(n);
        if (threads <= 1 || n < parallel_min) {
            for (std::size_t c = 0; c < nc; ++c)
                f(c * chunk, c + 1 == nc ? n : (c + 1) * chunk, c);
            return;
        }
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, nc, 1),
            [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t c = r.begin(); c < r.end(); ++c)
                    f(c * chunk, c + 1 == nc ? n : (c + 1) * chunk, c);
            },
            tbb::simple_partitioner());
    }
};

} // namespace grains
