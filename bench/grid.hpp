#pragma once
// The per-octave angle grid the benchmarks build interpolants on: phi_min, 2^k (1 + j/M) between,
// 90 (the nodes of tablegen's per-octave grid); or, for the binary-search variant, the same nodes
// nudged off the lattice.
#include <cmath>
#include <vector>

namespace granflow::bench {

inline std::vector<double> per_octave_grid(int M, double lo, bool lattice = true) {
    std::vector<double> g{lo};
    for (int k = -8; k < 7; ++k)
        for (int j = 0; j < M; ++j) {
            const double v = std::ldexp(1.0 + double(j) / M, k);
            if (v > lo && v < 90.0) g.push_back(lattice ? v : std::nextafter(v, 0.0));
        }
    g.push_back(90.0);
    return g;
}

}  // namespace granflow::bench
