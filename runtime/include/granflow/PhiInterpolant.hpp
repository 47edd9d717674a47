#pragma once
// Piecewise-polynomial interpolation in phi of several quantities tabulated on one strictly
// increasing grid: on each interval, the degree-p Lagrange polynomial through the p+1 nearest
// nodes, stored as monomials in the local variable t = (phi - phi_i)/(phi_{i+1} - phi_i).
//
// The coefficients depend on phi only through sin^2(phi), so they are even about 90 deg; a grid
// ending at 90 is continued by its mirror image, and the last intervals keep centred stencils.
// On a per-octave grid (nodes 2^k (1 + j/M), PhiGrid.hpp, whose first and last nodes may sit
// between lattice points) the interval of a phi comes from the bits of the double; on any other
// grid, from a binary search.
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace granflow {

class PhiInterpolant {
public:
    /// values[q] holds quantity q at every node. degree in [1, 9], at most nodes - 1.
    PhiInterpolant(std::span<const double> phi, const std::vector<std::vector<double>>& values, int degree);

    std::size_t quantities() const { return nq_; }
    int degree() const { return degree_; }
    double phi_min() const { return lo_; }
    double phi_max() const { return hi_; }
    bool per_octave() const { return octave_m_ > 0; }
    /// Bytes held by the interpolant's coefficients and grid.
    std::size_t bytes() const;

    /// Batch: out[i * quantities() + q] = quantity q at phi[i]. Every phi must lie in
    /// [phi_min, phi_max]; one outside is an Error naming its index and value (never extrapolated).
    void evaluate(std::span<const double> phi, std::span<double> out) const;

    /// The hot path behind evaluate(), for a phi already known to lie in [phi_min, phi_max].
    void evaluate_in_range(double phi, double* out) const {
        const std::size_t i = interval(phi);
        const double t = (phi - x_[i]) * inv_h_[i];
        const double* c = &coef_[i * stride_];  // highest power first
        for (std::size_t q = 0; q < nq_; ++q) out[q] = c[q];
        for (int k = 1; k <= degree_; ++k) {
            c += nq_;
            for (std::size_t q = 0; q < nq_; ++q) out[q] = out[q] * t + c[q];
        }
    }

private:
    std::size_t interval(double phi) const {
        if (octave_m_ > 0) {
            const std::uint64_t b = std::bit_cast<std::uint64_t>(phi);
            const long e = static_cast<long>(b >> 52) - 1023;
            const double m = std::bit_cast<double>((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
            const long j = static_cast<long>((m - 1.0) * octave_m_);
            const long idx = e * octave_m_ + j - octave_first_;
            return static_cast<std::size_t>(std::clamp(idx, 0L, static_cast<long>(n_) - 1));
        }
        return search(phi);
    }
    std::size_t search(double phi) const;

    std::size_t nq_ = 0, stride_ = 0, n_ = 0;
    int degree_ = 0;
    double lo_ = 0, hi_ = 0;
    std::vector<double> x_, inv_h_;  // interval starts and 1/widths
    std::vector<double> coef_;       // [interval][power, highest first][quantity]
    // Per-octave lookup: phi = 2^e (1 + j/M + ...) lies in interval e M + j - first.
    int octave_m_ = 0;
    long octave_first_ = 0;
};

}  // namespace granflow
