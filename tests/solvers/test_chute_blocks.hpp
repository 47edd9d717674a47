#pragma once
// Shared by the chute part tests: the bordered block-tridiagonal matrix written out densely, from
// the layout documented in ChuteNewton.hpp, and central finite differences of a residual.
#include <Eigen/Dense>

#include <algorithm>
#include <functional>
#include <vector>

#include "../../solvers/src/problems/chute/ChuteNewton.hpp"

namespace granflow::test {

/// J as a dense (2n + 1)^2 matrix: rows and columns (first unknowns, second unknowns, border).
/// node[0].L and node[n - 1].U lie outside the matrix and are left out.
inline Eigen::MatrixXd dense(const solvers::chute::Blocks& J) {
    const int n = static_cast<int>(J.node.size()), m = 2 * n + 1;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
    auto put = [&](int i, int j, const double* B) {
        M(i, j) = B[0], M(i, n + j) = B[1], M(n + i, j) = B[2], M(n + i, n + j) = B[3];
    };
    for (int i = 0; i < n; ++i) {
        const auto& b = J.node[i];
        put(i, i, b.D);
        if (i > 0) put(i, i - 1, b.L);
        if (i + 1 < n) put(i, i + 1, b.U);
        M(i, m - 1) = b.c[0], M(n + i, m - 1) = b.c[1];
    }
    M(m - 1, m - 2) = J.border_S, M(m - 1, m - 1) = J.border_a;
    for (int k = 0; k < std::min(n, solvers::chute::Blocks::kBorderReach); ++k) M(m - 1, n - 1 - k) += J.border_s[k];
    return M;
}

/// The Jacobian of R by central differences, column j with step h[j].
inline Eigen::MatrixXd central_differences(const std::function<void(const std::vector<double>&, std::vector<double>&)>& R,
                                           const std::vector<double>& X, const std::vector<double>& h) {
    const int m = static_cast<int>(X.size());
    Eigen::MatrixXd F(m, m);
    std::vector<double> Rp, Rm;
    for (int j = 0; j < m; ++j) {
        std::vector<double> Xp = X, Xm = X;
        Xp[j] += h[j], Xm[j] -= h[j];
        R(Xp, Rp), R(Xm, Rm);
        for (int i = 0; i < m; ++i) F(i, j) = (Rp[i] - Rm[i]) / (2 * h[j]);
    }
    return F;
}

}  // namespace granflow::test
