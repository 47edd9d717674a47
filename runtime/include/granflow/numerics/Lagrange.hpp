#pragma once
// Lagrange interpolation through n + 1 nodes: the interpolating polynomial expanded in monomials.
#include <algorithm>
#include <cstddef>
#include <span>

namespace granflow::numerics {

/// The coefficients c_k (lowest power first) of the polynomial p(t) = sum_k c_k t^k of degree
/// n = t.size() - 1 through (t[a], y[a]): p = sum_a y[a] l_a(t), with each Lagrange basis
/// polynomial l_a(t) = prod_{b != a} (t - t[b])/(t[a] - t[b]) expanded by multiplying in one
/// factor at a time. In long double; `basis` is scratch of n + 1 values. The nodes must differ.
template <class Y>
void lagrange_monomials(std::span<const long double> t, const Y& y, std::span<long double> poly,
                        std::span<long double> basis) {
    const int degree = static_cast<int>(t.size()) - 1;
    std::fill(poly.begin(), poly.end(), 0.0L);
    for (int a = 0; a <= degree; ++a) {
        std::fill(basis.begin(), basis.end(), 0.0L);
        basis[0] = 1.0L;
        int deg = 0;
        long double denom = 1.0L;
        for (int b = 0; b <= degree; ++b) {
            if (b == a) continue;
            for (int k = deg + 1; k > 0; --k) basis[k] = basis[k - 1] - t[b] * basis[k];
            basis[0] = -t[b] * basis[0];
            ++deg;
            denom *= t[a] - t[b];
        }
        const long double w = y(a) / denom;
        for (int k = 0; k <= degree; ++k) poly[k] += w * basis[k];
    }
}

}  // namespace granflow::numerics
