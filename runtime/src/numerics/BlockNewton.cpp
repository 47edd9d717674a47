#include "granflow/numerics/BlockNewton.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "granflow/base/Error.hpp"

namespace granflow::numerics {

namespace {

[[noreturn]] void singular_pivot(int i, double det) {
    throw make_error("the Newton matrix is singular at node ", i, " (pivot block determinant ", det, ")");
}

inline void invert(const double* M, std::array<double, 4>& out, int i) {
    const double det = M[0] * M[3] - M[1] * M[2];
    if (!(std::fabs(det) > 0) || !std::isfinite(det)) singular_pivot(i, det);
    out = {M[3] / det, -M[1] / det, -M[2] / det, M[0] / det};
}

// Forward elimination: D'_i = D_i - L_i inv(D'_{i-1}) U_{i-1}, with the right side and the
// border column carried along; y[i] = (y0, y1, z0, z1).
void eliminate(const Blocks& J, const double* rhs_s, const double* rhs_S, BlockWork& w) {
    const int n = static_cast<int>(J.node.size());
    auto& inv = w.inv;
    auto& y = w.y;
    double Dp[4];
    std::copy(J.node[0].D, J.node[0].D + 4, Dp);
    y[0] = {rhs_s[0], rhs_S[0], J.node[0].c[0], J.node[0].c[1]};
    invert(Dp, inv[0], 0);
    for (int i = 1; i < n; ++i) {
        const auto& B = J.node[i];
        const auto& Ip = inv[i - 1];
        const double* Up = J.node[i - 1].U;
        // W = L_i inv(D'_{i-1})
        const double W[4] = {B.L[0] * Ip[0] + B.L[1] * Ip[2], B.L[0] * Ip[1] + B.L[1] * Ip[3],
                             B.L[2] * Ip[0] + B.L[3] * Ip[2], B.L[2] * Ip[1] + B.L[3] * Ip[3]};
        Dp[0] = B.D[0] - (W[0] * Up[0] + W[1] * Up[2]);
        Dp[1] = B.D[1] - (W[0] * Up[1] + W[1] * Up[3]);
        Dp[2] = B.D[2] - (W[2] * Up[0] + W[3] * Up[2]);
        Dp[3] = B.D[3] - (W[2] * Up[1] + W[3] * Up[3]);
        const auto& q = y[i - 1];
        y[i] = {rhs_s[i] - (W[0] * q[0] + W[1] * q[1]), rhs_S[i] - (W[2] * q[0] + W[3] * q[1]),
                B.c[0] - (W[0] * q[2] + W[1] * q[3]), B.c[1] - (W[2] * q[2] + W[3] * q[3])};
        invert(Dp, inv[i], i);
    }
}

}  // namespace

void solve_blocks(const Blocks& J, const std::vector<double>& rhs, std::vector<double>& x, BlockWork& w) {
    const int n = static_cast<int>(J.node.size());
    w.inv.resize(n), w.y.resize(n);
    x.resize(2 * n + 1);
    eliminate(J, rhs.data(), rhs.data() + n, w);
    // Every x_i is affine in the border unknown: x_i = p_i - z_i a, with p_N = inv(D'_N) y_N,
    // z_N = inv(D'_N) c'_N and p_i = inv(D'_i)(y_i - U_i p_{i+1}) (z alike) below. The border
    // row, J.border_S m_N + sum_k J.border_s[k] s_{N-k} + J.border_a a = rhs_a, then gives a.
    double num = rhs[2 * n], den = J.border_a;
    double pn[2] = {0, 0}, zn[2] = {0, 0};
    int reach = 1;  // the border row's reach into s: 1 + its last nonzero
    for (int k = 1; k < Blocks::kBorderReach; ++k)
        if (J.border_s[k] != 0) reach = k + 1;
    for (int k = 0; k < std::min(n, reach); ++k) {
        const int i = n - 1 - k;
        const auto& I = w.inv[i];
        const auto& q = w.y[i];
        const double* U = J.node[i].U;
        const double r0 = q[0] - (k ? U[0] * pn[0] + U[1] * pn[1] : 0.0), r1 = q[1] - (k ? U[2] * pn[0] + U[3] * pn[1] : 0.0);
        const double c0 = q[2] - (k ? U[0] * zn[0] + U[1] * zn[1] : 0.0), c1 = q[3] - (k ? U[2] * zn[0] + U[3] * zn[1] : 0.0);
        pn[0] = I[0] * r0 + I[1] * r1, pn[1] = I[2] * r0 + I[3] * r1;
        zn[0] = I[0] * c0 + I[1] * c1, zn[1] = I[2] * c0 + I[3] * c1;
        const double bm = k == 0 ? J.border_S : 0.0;
        num -= J.border_s[k] * pn[0] + bm * pn[1];
        den -= J.border_s[k] * zn[0] + bm * zn[1];
    }
    if (!(std::fabs(den) > 0)) throw make_error("the Newton matrix is singular in its border row");
    const double x_a = num / den;
    x[2 * n] = x_a;
    double* x_s = x.data();
    double* x_S = x_s + n;
    double nx_s = 0, nx_S = 0;  // x_{i+1}
    for (int i = n - 1; i >= 0; --i) {
        const auto& Ii = w.inv[i];
        const auto& qi = w.y[i];
        const double* U = J.node[i].U;
        const double r0 = qi[0] - qi[2] * x_a - (i + 1 < n ? U[0] * nx_s + U[1] * nx_S : 0.0);
        const double r1 = qi[1] - qi[3] * x_a - (i + 1 < n ? U[2] * nx_s + U[3] * nx_S : 0.0);
        x_s[i] = nx_s = Ii[0] * r0 + Ii[1] * r1;
        x_S[i] = nx_S = Ii[2] * r0 + Ii[3] * r1;
    }
}

namespace {

// The damped step from X along dX: halve until the scaled residual falls below `res` (and the
// trial is in the domain). Below o.accept the full step is taken as it is (pure Newton): there
// the scaled residual sits at its rounding floor and no longer sees a smooth error in X (the
// energy rows are scaled by h^2), which the step still removes. True, with X, R and J moved to
// the trial, if one was accepted: the accepted trial's residual and Jacobian serve the next
// iteration (swapped in, not recomputed).
bool damped_step(NewtonSystem& f, std::vector<double>& X, NewtonWork& s, double& res, bool& left_domain,
                 const NewtonOptions& o) {
    const std::size_t n = X.size();
    double lambda = 1;
    for (int k = 0; k < o.max_halvings; ++k, lambda *= 0.5) {
        for (std::size_t i = 0; i < n; ++i) s.Z[i] = X[i] + lambda * s.dX[i];
        if (!f.admit(s.Z)) continue;
        try {
            f.evaluate(s.Z, s.R2, s.J2);
        } catch (const Error&) {
            left_domain = true;
            continue;
        }
        const double r2 = f.scaled_norm(s.R2, s.Z);
        if (r2 < res || (res < o.accept && r2 < o.accept)) {
            X.swap(s.Z), s.R.swap(s.R2), std::swap(s.J, s.J2);
            res = r2;
            return true;
        }
    }
    return false;
}

}  // namespace

NewtonResult damped_newton(NewtonSystem& f, std::vector<double>& X, NewtonWork& s, const NewtonOptions& o) {
    const std::size_t n = X.size();
    s.R.resize(n), s.R2.resize(n), s.dX.resize(n), s.Z.resize(n), s.neg.resize(n);
    NewtonResult r;
    r.history.reserve(o.max_iterations + 1);
    f.evaluate(X, s.R, s.J);
    double res = f.scaled_norm(s.R, X);
    r.history.push_back(res);
    // At least one step: a start below the tolerance (a good warm start on a fine mesh) can still
    // be off by a smooth error the scaled residual does not see; the step tells.
    int it = 0;
    for (; it < o.max_iterations && (it == 0 || !(res < o.tolerance)); ++it) {
        for (std::size_t i = 0; i < n; ++i) s.neg[i] = -s.R[i];
        solve_blocks(s.J, s.neg, s.dX, s.blocks);
        // A Newton step below 1e-13 of the solution is rounding: X is converged. (On fine meshes
        // the scaled residual's rounding floor can sit above 1e-13, so the residual test alone
        // would spend a line search on noise.)
        if (f.relative_step(s.dX, X) < o.rounding && res < o.accept) break;
        if (!damped_step(f, X, s, res, r.left_domain, o)) {
            // No step lowers the residual: at rounding level that is convergence, otherwise failure.
            f.evaluate(X, s.R, s.J);  // the system's state back at X
            break;
        }
        r.history.push_back(res);
    }
    r.iterations = it;
    r.residual = res;
    r.converged = res < o.accept;
    return r;
}

}  // namespace granflow::numerics
