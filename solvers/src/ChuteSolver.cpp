#include "granflow/solvers/ChuteSolver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "granflow/Closures.hpp"
#include "granflow/Error.hpp"

namespace granflow::solvers {

namespace {

struct Nu {
    double nu, dnu_dT, dnu_da;
};

double G_of(const ChuteProblem& p, double nu) {
    return p.jenkins ? closures::G_jenkins(nu) : closures::G_savage(nu, p.nu_inf);
}
double dG_of(const ChuteProblem& p, double nu) { return closures::dG_savage_dnu(nu, p.jenkins ? 1.0 : p.nu_inf); }

// beta and w = kappa/beta at nu, with their nu-derivatives (central differences of the closures).
struct Mode {
    double beta, w, dbeta, dw;
};
Mode mode(const ChuteProblem& p, double nu) {
    auto f = [&](double x, double& beta, double& w) {
        const double G = G_of(p, x);
        beta = p.beta_kinetic ? closures::beta_kinetic(G, p.coefficients.A) : p.beta;
        w = (p.kappa_kinetic ? closures::kappa_kinetic(G) : p.kappa) / beta;
    };
    Mode m{};
    f(nu, m.beta, m.w);
    if (p.beta_kinetic || p.kappa_kinetic) {
        const double h = 1e-7;
        double bp, wp, bm, wm;
        f(nu + h, bp, wp);
        f(nu - h, bm, wm);
        m.dbeta = (bp - bm) / (2 * h);
        m.dw = (wp - wm) / (2 * h);
    }
    return m;
}

// nu from a(nu, T) = a (2.47) with a0 = a/L_c: F(nu) = (a/L_c) L(nu) + rho_s nu (1 + 2G) T - a,
// increasing in nu, F(nu_c) >= 0 for T >= 0; safeguarded Newton on [nu0, nu_c]. Newton is
// quadratic here, so once a step is below 1e-9 nu one more step reaches rounding.
Nu solve_nu(const ChuteProblem& p, double a, double Lc, double T, double guess) {
    const double L0 = std::log(p.nu_inf - p.nu0);
    auto F = [&](double x, double& dF) {
        const double G = G_of(p, x), dG = dG_of(p, x);
        dF = a / Lc / (p.nu_inf - x) + p.rho_s * T * (1 + 2 * G + 2 * x * dG);
        return a / Lc * (L0 - std::log(p.nu_inf - x)) + p.rho_s * x * (1 + 2 * G) * T - a;
    };
    double lo = p.nu0, hi = p.nu_center, d;
    if (F(lo, d) > 0)
        throw make_error("chute: T = ", T, " m^2/s^2 needs nu below nu0 = ", p.nu0,
                         " to keep a uniform (the collisional part alone exceeds a)");
    double x = std::clamp(guess, lo, hi);
    bool last = false;
    for (int it = 0; it < 100; ++it) {
        const double f = F(x, d);
        if (f == 0) break;
        if (f > 0) hi = x;
        else lo = x;
        double next = x - f / d;
        if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
        const bool small = std::fabs(next - x) <= 1e-9 * x;
        x = next;
        if (last || hi - lo <= 4e-16 * x) break;
        last = small;
    }
    F(x, d);
    const double G = G_of(p, x);
    const double L = L0 - std::log(p.nu_inf - x);
    return {x, -p.rho_s * x * (1 + 2 * G) / d, -(L / Lc - 1) / d};
}

// The Newton matrix: per node i, the 2x2 blocks coupling (energy or boundary row, S row) to
// (s, S) at i - 1, i and i + 1, a column for a; and the last row S_N - a tan(delta).
struct Blocks {
    struct Node {
        double L[4] = {}, D[4] = {}, U[4] = {}, c[2] = {};  // row-major 2x2
    };
    std::vector<Node> node;
    double border_S = 1, border_a = 0;
};

// Solves J dX = rhs for the bordered block-tridiagonal J: block Thomas elimination carrying the
// a column, then a from the border row, then back substitution. O(N), no fill-in.
void solve_blocks(const Blocks& J, std::vector<std::array<double, 4>>& inv, std::vector<std::array<double, 4>>& y,
                  const double* rhs_s, const double* rhs_S, double rhs_a, double* x_s, double* x_S, double& x_a) {
    const int n = static_cast<int>(J.node.size());
    inv.resize(n), y.resize(n);  // y[i] = (y0, y1, z0, z1): right side and a column after elimination
    auto invert = [&](const double* M, std::array<double, 4>& out, int i) {
        const double det = M[0] * M[3] - M[1] * M[2];
        if (!(std::fabs(det) > 0) || !std::isfinite(det))
            throw make_error("chute: the Newton matrix is singular at node ", i, " (pivot block determinant ", det, ")");
        out = {M[3] / det, -M[1] / det, -M[2] / det, M[0] / det};
    };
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
    // x_N = inv(D'_N)(y_N - z_N a); the border row J.border_S S_N + J.border_a a = rhs_a gives a.
    const auto& I = inv[n - 1];
    const auto& q = y[n - 1];
    const double P1 = I[2] * q[0] + I[3] * q[1], Q1 = I[2] * q[2] + I[3] * q[3];
    const double den = J.border_a - J.border_S * Q1;
    if (!(std::fabs(den) > 0)) throw make_error("chute: the Newton matrix is singular in its border row");
    x_a = (rhs_a - J.border_S * P1) / den;
    double nx_s = 0, nx_S = 0;  // x_{i+1}
    for (int i = n - 1; i >= 0; --i) {
        const auto& Ii = inv[i];
        const auto& qi = y[i];
        const double* U = J.node[i].U;
        const double r0 = qi[0] - qi[2] * x_a - (i + 1 < n ? U[0] * nx_s + U[1] * nx_S : 0.0);
        const double r1 = qi[1] - qi[3] * x_a - (i + 1 < n ? U[2] * nx_s + U[3] * nx_S : 0.0);
        x_s[i] = nx_s = Ii[0] * r0 + Ii[1] * r1;
        x_S[i] = nx_S = Ii[2] * r0 + Ii[3] * r1;
    }
}

// An initial guess at half-width b from a solution at a smaller half-width b0: a and S scale
// with b (S(b) = a tan(delta) = rho_bar g b), S keeps its shape in y/b; T keeps its shape in the
// distance from the wall, b - y (the layers), scaled as T_w ~ a, and is zero beyond b0.
ChuteSolution widen(const ChuteSolution& x, double b) {
    const double b0 = x.y.back(), r = b / b0;
    const std::size_t n = x.y.size();
    auto at = [&](const std::vector<double>& f, double y) {
        const auto it = std::upper_bound(x.y.begin(), x.y.end(), y);
        const std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - x.y.begin() - 1, 0), n - 2);
        const double t = std::clamp((y - x.y[i]) / (x.y[i + 1] - x.y[i]), 0.0, 1.0);
        return f[i] + t * (f[i + 1] - f[i]);
    };
    ChuteSolution w;
    w.a = x.a * r;
    w.y.push_back(0);
    w.s.push_back(0);
    w.S.push_back(0);
    w.nu.push_back(x.nu.front());
    for (std::size_t i = 1; i < n; ++i) {
        const double y = b - (b0 - x.y[i]);  // the same distance from the wall
        w.y.push_back(y);
        w.s.push_back(std::sqrt(r) * x.s[i]);
        w.S.push_back(r * at(x.S, y / r));
        w.nu.push_back(x.nu[i]);
    }
    return w;
}

// Continuation in the half-width from b = 16d (solved directly) to p's: steps in log b, grown
// after a success (up to 4x), halved after a failure. A step below 0.1% means the solution
// branch ends there: the error says where, and what the last solution looked like.
ChuteSolution continue_in_width(const ChuteProblem& p, int points) {
    ChuteProblem q = p;
    double b = 16;
    q.half_width_d = b;
    ChuteSolution x = solve_chute(q, points);
    const double max_step = std::log(4.0);
    double step = max_step;
    std::string last_error;
    while (b < p.half_width_d) {
        const double next = std::min(p.half_width_d, b * std::exp(step));
        q.half_width_d = next;
        try {
            const ChuteSolution w = widen(x, next * p.d);
            x = solve_chute(q, points, &w);
            b = next;
            step = std::min(2 * step, max_step);
        } catch (const Error& e) {
            last_error = e.what();
            step *= 0.5;
            if (step < 1e-3) {
                double Tmax = 0, numin = 1;
                for (std::size_t i = 0; i < x.T.size(); ++i) Tmax = std::max(Tmax, x.T[i]), numin = std::min(numin, x.nu[i]);
                const double tand = std::tan(p.wall_friction_deg * std::numbers::pi / 180);
                throw make_error(
                    "chute: no steady solution at b/d = ", p.half_width_d, " (phi = ", p.phi_deg, " deg, delta = ",
                    p.wall_friction_deg, " deg, nu_wall = ", p.nu_wall, ", nu_center = ", p.nu_center,
                    "): continuation in the width finds the solution branch ending near b/d = ", b, ". There T peaks at ",
                    Tmax / x.T_wall, " T_w inside the wall layer and nu falls to ", numin, " (nu0 = ", p.nu0,
                    "): shear heating near the wall (tan(delta) = ", tand, " against (AD)^1/2 = ",
                    std::sqrt(p.coefficients.A * p.coefficients.D),
                    ") lifts T above its wall value inside the layer, so nu falls below nu_wall there; the branch ends "
                    "as nu reaches nu0, and wider channels have no steady state with nu >= nu0 for these parameters "
                    "(docs/extremes.md). Last solver message: ", last_error);
            }
        }
    }
    return x;
}

}  // namespace

ChuteSolution solve_chute(const ChuteProblem& p, int points, const ChuteSolution* start) {
    if (points < 8) throw make_error("chute: points = ", points, " is below the allowed minimum 8");
    // From the crude start, Newton on a fine mesh is damped for many iterations (the max-norm of
    // the scaled residual rises under full steps); continuation from 201 points avoids that, so
    // the cost stays linear in the point count.
    ChuteSolution coarse;
    if (!start && p.half_width_d > 64) {
        // Wide channels: from the crude start Newton can stall (b = 2000d at phi = 90 deg did).
        // Continuation in b instead (continue_in_width above), which also finds where the
        // solution branch ends when the model has no solution.
        coarse = continue_in_width(p, std::min(points, 201));
        start = &coarse;
    } else if (!start && points > 401) {
        coarse = solve_chute(p, 201);
        start = &coarse;
    }
    const int N = points - 1;
    const double b = p.half_width_d * p.d, A = p.coefficients.A, D = p.coefficients.D;
    const double tand = std::tan(p.wall_friction_deg * std::numbers::pi / 180);
    const double Lc = std::log((p.nu_inf - p.nu0) / (p.nu_inf - p.nu_center));
    const double Lw = std::log((p.nu_inf - p.nu0) / (p.nu_inf - p.nu_wall));
    const double Gw = G_of(p, p.nu_wall);
    const double K2 = 1.0 / (2 * A * p.d * p.d);

    // Mesh graded toward the wall: eta = b - y = b sinh(alpha (1 - t))/sinh(alpha); the wall
    // spacing is about L/4 at 100 points and halves with the point count, where L is the
    // smaller of d and the length over which T decays in the core, l = d (2 kappa A/(beta^2 D))^(1/2)
    // (2.6 d in the paper's case, 0.004 d at phi = 0.01 deg, where A ~ 1e-7). alpha does not
    // depend on the point count, so the mesh on 2N + 1 points halves every interval of the one
    // on N + 1.
    const Mode mc = mode(p, p.nu_center);
    const double ell = p.d * std::sqrt(2 * mc.w * mc.beta * A / (mc.beta * mc.beta * D));  // w beta = kappa
    const double hw = std::min(b / N, 0.25 * std::min(p.d, ell) * 100.0 / N);
    double alpha = 0;
    if (N * hw / b < 1) {
        double lo = 1e-6, hi = 50;
        for (int i = 0; i < 200; ++i) {
            const double m = 0.5 * (lo + hi);
            (m / std::sinh(m) > N * hw / b ? lo : hi) = m;
        }
        alpha = 0.5 * (lo + hi);
    }
    std::vector<double> y(N + 1), h(N);
    for (int i = 0; i <= N; ++i) {
        const double t = double(i) / N;
        y[i] = alpha > 0 ? b * (1 - std::sinh(alpha * (1 - t)) / std::sinh(alpha)) : b * t;
    }
    y[0] = 0, y[N] = b;
    for (int i = 0; i < N; ++i) h[i] = y[i + 1] - y[i];

    // Unknowns: s_0..s_N, S_0..S_N, a.
    const int n = 2 * (N + 1) + 1, iS = N + 1, ia = n - 1;
    std::vector<double> X(n);
    auto s_wall = [&](double aa, double& ds_da) {
        const double Tw = aa * (1 - Lw / Lc) / (p.rho_s * p.nu_wall * (1 + 2 * Gw));
        const double sw = std::sqrt(Tw);
        ds_da = sw / (2 * aa);
        return sw;
    };
    double dsw;
    std::vector<Nu> nu(N + 1);
    std::vector<Mode> md(N + 1);
    if (start && start->y.size() >= 2 && start->a > 0 && std::fabs(start->y.back() - b) <= 1e-12 * b) {
        // Warm start from another solve of the same problem, linearly interpolated.
        std::size_t k = 0;
        for (int i = 0; i <= N; ++i) {
            while (k + 2 < start->y.size() && start->y[k + 1] < y[i]) ++k;
            const double t = std::clamp((y[i] - start->y[k]) / (start->y[k + 1] - start->y[k]), 0.0, 1.0);
            auto lerp = [&](const std::vector<double>& f) { return f[k] + t * (f[k + 1] - f[k]); };
            X[i] = lerp(start->s);
            X[iS + i] = lerp(start->S);
            nu[i].nu = lerp(start->nu);
        }
        X[ia] = start->a;
    } else {
        const double a = p.rho_s * p.nu_center * p.g * b / tand;
        const double sw0 = s_wall(a, dsw);
        for (int i = 0; i <= N; ++i) {
            X[i] = sw0 * std::pow(y[i] / b, 4);
            X[iS + i] = p.g * p.rho_s * p.nu_center * y[i];
        }
        X[ia] = a;
    }

    // The residual of the discrete equations at Z and, with J, their Jacobian.
    auto residual = [&](const std::vector<double>& Z, std::vector<double>& R, Blocks* J) {
        const double aa = Z[ia];
        for (int i = 0; i <= N; ++i) {
            nu[i] = solve_nu(p, aa, Lc, Z[i] * Z[i], nu[i].nu > 0 ? nu[i].nu : p.nu_center);
            md[i] = mode(p, nu[i].nu);
        }
        R.assign(n, 0.0);
        if (J) J->node.assign(N + 1, Blocks::Node{});
        R[0] = Z[0];
        if (J) J->node[0].D[0] = 1;
        auto dnu_ds = [&](int j) { return nu[j].dnu_dT * 2 * Z[j]; };
        for (int i = 1; i < N; ++i) {
            // ((w s')')_i - beta_i s_i K2 (D - S_i^2/(a^2 A)), w at the half nodes by averaging.
            const double hm = h[i - 1], hp = h[i], q = 2 / (hm + hp);
            const double wp = 0.5 * (md[i].w + md[i + 1].w), wm = 0.5 * (md[i].w + md[i - 1].w);
            const double gp = (Z[i + 1] - Z[i]) / hp, gm = (Z[i] - Z[i - 1]) / hm;
            const double S = Z[iS + i], bracket = D - S * S / (aa * aa * A), c = md[i].beta * K2 * bracket;
            R[i] = q * (wp * gp - wm * gm) - c * Z[i];
            if (!J) continue;
            // Through nu(s^2, a): w at i-1, i, i+1 and beta at i.
            auto& B = J->node[i];
            B.L[0] = q * wm / hm + q * (-0.5 * md[i - 1].dw * dnu_ds(i - 1) * gm);
            B.U[0] = q * wp / hp + q * (0.5 * md[i + 1].dw * dnu_ds(i + 1) * gp);
            B.D[0] = -q * wp / hp - q * wm / hm - c + q * 0.5 * md[i].dw * dnu_ds(i) * (gp - gm) -
                     md[i].dbeta * dnu_ds(i) * K2 * bracket * Z[i];
            B.D[1] = md[i].beta * K2 * 2 * Z[i] * S / (aa * aa * A);
            const double dw_da_p = 0.5 * (md[i].dw * nu[i].dnu_da + md[i + 1].dw * nu[i + 1].dnu_da);
            const double dw_da_m = 0.5 * (md[i].dw * nu[i].dnu_da + md[i - 1].dw * nu[i - 1].dnu_da);
            B.c[0] = q * (dw_da_p * gp - dw_da_m * gm) - Z[i] * md[i].beta * K2 * 2 * S * S / (aa * aa * aa * A) -
                     Z[i] * md[i].dbeta * nu[i].dnu_da * K2 * bracket;
        }
        const double sw = s_wall(aa, dsw);
        R[N] = Z[N] - sw;
        if (J) J->node[N].D[0] = 1, J->node[N].c[0] = -dsw;
        R[iS] = Z[iS];
        if (J) J->node[0].D[3] = 1;
        for (int i = 1; i <= N; ++i) {
            const double f = p.g * p.rho_s * h[i - 1] / 2;
            R[iS + i] = Z[iS + i] - Z[iS + i - 1] - f * (nu[i - 1].nu + nu[i].nu);
            if (!J) continue;
            auto& B = J->node[i];
            B.D[3] = 1;
            B.L[3] = -1;
            B.L[2] = -f * dnu_ds(i - 1);
            B.D[2] = -f * dnu_ds(i);
            B.c[1] = -f * (nu[i - 1].dnu_da + nu[i].dnu_da);
        }
        R[ia] = Z[iS + N] - aa * tand;
        if (J) J->border_S = 1, J->border_a = -tand;
    };
    // Scaled residual: each equation over its own size.
    auto scaled = [&](const std::vector<double>& R, const std::vector<double>& Z) {
        const double sc = std::max(Z[N], 1e-300), Sc = std::max(Z[iS + N], 1e-300);
        double m = std::fabs(R[0]) / sc;
        for (int i = 1; i < N; ++i) m = std::max(m, std::fabs(R[i]) * h[i - 1] * h[i] / sc);
        m = std::max(m, std::fabs(R[N]) / sc);
        for (int i = 0; i <= N; ++i) m = std::max(m, std::fabs(R[iS + i]) / Sc);
        return std::max(m, std::fabs(R[ia]) / Sc);
    };

    ChuteSolution out;
    std::vector<double> R(n), R2(n), dX(n), Z(n), neg(n);
    Blocks J, J2;
    std::vector<std::array<double, 4>> inv, yw;
    residual(X, R, &J);
    double res = scaled(R, X);
    int it = 0;
    bool needed_below_nu0 = false;
    for (; it < 60 && !(res < 1e-13); ++it) {
        for (int i = 0; i < n; ++i) neg[i] = -R[i];
        solve_blocks(J, inv, yw, neg.data(), neg.data() + iS, neg[ia], dX.data(), dX.data() + iS, dX[ia]);
        // A Newton step below 1e-13 of the solution is rounding: X is converged. (On fine meshes
        // the scaled residual's rounding floor can sit above 1e-13, so the residual test alone
        // would spend a line search on noise.)
        double step = std::fabs(dX[ia]) / X[ia];
        const double sc = std::max(X[N], 1e-300), Sc = std::max(X[iS + N], 1e-300);
        for (int i = 0; i <= N; ++i) step = std::max({step, std::fabs(dX[i]) / sc, std::fabs(dX[iS + i]) / Sc});
        if (step < 1e-13 && res < 1e-10) break;
        // Damped step: halve until the scaled residual falls (and every nu stays in the domain).
        // The accepted trial's residual and Jacobian serve the next iteration.
        double lambda = 1;
        bool accepted = false;
        double best = res;
        for (int k = 0; k < 30 && !accepted; ++k, lambda *= 0.5) {
            for (int i = 0; i < n; ++i) Z[i] = X[i] + lambda * dX[i];
            if (!(Z[ia] > 0)) continue;
            for (int i = 1; i <= N; ++i) Z[i] = std::fabs(Z[i]);
            try {
                residual(Z, R2, &J2);
            } catch (const Error&) {
                needed_below_nu0 = true;  // the only error solve_nu raises
                continue;
            }
            const double r2 = scaled(R2, Z);
            if (r2 < res) {
                X.swap(Z), R.swap(R2), std::swap(J, J2);
                best = r2;
                accepted = true;
            }
        }
        if (!accepted) {
            // No step lowers the residual: at rounding level that is convergence, otherwise failure.
            residual(X, R, &J);  // restores nu and the modes at X
            break;
        }
        res = best;
    }
    if (!(res < 1e-10)) {
        if (needed_below_nu0) {
            double Tmax = 0, numin = 1;
            for (int i = 0; i <= N; ++i) Tmax = std::max(Tmax, X[i] * X[i]), numin = std::min(numin, nu[i].nu);
            throw make_error(
                "chute: no solution with nu >= nu0 found at b/d = ", p.half_width_d, ", nu_wall = ", p.nu_wall,
                ", phi = ", p.phi_deg, " deg, delta = ", p.wall_friction_deg, " deg: Newton stalled at scaled residual ", res,
                " after ", it, " iterations, with T up to ", Tmax, " m^2/s^2 against T_w = ", X[N] * X[N],
                " and nu down to ", numin, ", and its steps needed nu below nu0 = ", p.nu0,
                ", where the collisional pressure alone exceeds a. This is most likely the model's limit, not the grid's: shear heating "
                "near the wall (tan(delta) = ", tand, " against (AD)^1/2 = ", std::sqrt(A * D),
                ") raises T above its wall value inside the layer, more so the wider the channel, and nu must fall "
                "below nu_wall there (docs/extremes.md). No profile returned.");
        }
        throw make_error("chute: Newton did not converge in ", it, " iterations (scaled residual ", res, ") at b/d = ",
                         p.half_width_d, ", nu_wall = ", p.nu_wall, "; no profile returned");
    }
    out.iterations = it + coarse.iterations;  // with the continuation's, if one was made
    out.residual = res;
    out.a = X[ia];
    out.a0 = out.a / Lc;
    out.y = y;
    out.s.resize(N + 1), out.T.resize(N + 1), out.nu.resize(N + 1), out.S.resize(N + 1), out.u_minus_us.assign(N + 1, 0.0);
    double mass = 0;
    for (int i = 0; i <= N; ++i) {
        out.s[i] = X[i];
        out.T[i] = X[i] * X[i];
        out.nu[i] = nu[i].nu;
        out.S[i] = X[iS + i];
    }
    for (int i = 0; i < N; ++i) mass += 0.5 * h[i] * (out.nu[i] + out.nu[i + 1]);
    out.nu_mean = mass / b;
    out.T_wall = out.T[N];
    // u' = -S beta s/(a A d); u - u_s from the wall inwards.
    auto du = [&](int i) { return -out.S[i] * md[i].beta * out.s[i] / (out.a * A * p.d); };
    for (int i = N - 1; i >= 0; --i) out.u_minus_us[i] = out.u_minus_us[i + 1] - 0.5 * h[i] * (du(i) + du(i + 1));
    out.dudy_wall = du(N);
    return out;
}

}  // namespace granflow::solvers
