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
    /// [phi_min, phi_max]; one outside is a BadInput naming its index and value (never extrapolated).
    void evaluate(std::span<const double> phi, std::span<double> out) const;

    /// The hot path behind evaluate(), for a phi already known to lie in [phi_min, phi_max]:
    /// writes quantities() values to out.
    void evaluate_in_range(double phi, double* out) const {
        const std::size_t i = interval(phi);
        const double t = (phi - x_[i]) * inv_h_[i];
        const double* c = &coef_[i * stride_];
        double r[kLanes];
        switch (degree_) {
            case 1: horner<1>(c, t, r); break;
            case 3: horner<3>(c, t, r); break;
            case 5: horner<5>(c, t, r); break;
            case 7: estrin7(c, t, r); break;
            case 9: horner<9>(c, t, r); break;
            default: horner_any(c, t, r); break;
        }
        for (std::size_t q = 0; q < nq_; ++q) out[q] = r[q];
    }

    /// At most this many quantities share one interpolant (A, A_normal, B, D).
    static constexpr std::size_t kLanes = 4;

private:
    // Horner in t for all lanes at once; the coefficients are [power, highest first][lane].
    template <int P>
    static void horner(const double* c, double t, double* r) {
        for (std::size_t q = 0; q < kLanes; ++q) r[q] = c[q];
        for (int k = 1; k <= P; ++k) {
            c += kLanes;
            for (std::size_t q = 0; q < kLanes; ++q) r[q] = r[q] * t + c[q];
        }
    }
    // Degree 7 by Estrin's scheme: depth 3 instead of 7, for the default degree.
    static void estrin7(const double* c, double t, double* r) {
        const double t2 = t * t, t4 = t2 * t2;
        for (std::size_t q = 0; q < kLanes; ++q) {
            auto k = [&](int power) { return c[(7 - power) * kLanes + q]; };
            const double p01 = k(0) + k(1) * t, p23 = k(2) + k(3) * t, p45 = k(4) + k(5) * t, p67 = k(6) + k(7) * t;
            r[q] = (p01 + p23 * t2) + (p45 + p67 * t2) * t4;
        }
    }
    void horner_any(const double* c, double t, double* r) const {
        for (std::size_t q = 0; q < kLanes; ++q) r[q] = c[q];
        for (int k = 1; k <= degree_; ++k) {
            c += kLanes;
            for (std::size_t q = 0; q < kLanes; ++q) r[q] = r[q] * t + c[q];
        }
    }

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
    std::vector<double> coef_;       // [interval][power, highest first][lane], lanes >= quantities zero
    // Per-octave lookup: phi = 2^e (1 + j/M + ...) lies in interval e M + j - first.
    int octave_m_ = 0;
    long octave_first_ = 0;
};

}  // namespace granflow
