#include "granflow/solvers/ChuteSolver.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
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
// increasing in nu, F(nu_c) >= 0 for T >= 0; safeguarded Newton on [nu0, nu_c].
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
    for (int it = 0; it < 100; ++it) {
        const double f = F(x, d);
        if (f > 0) hi = x;
        else lo = x;
        double next = x - f / d;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::fabs(next - x) <= 1e-15 * x) {
            x = next;
            break;
        }
        x = next;
    }
    F(x, d);
    const double G = G_of(p, x);
    const double L = L0 - std::log(p.nu_inf - x);
    return {x, -p.rho_s * x * (1 + 2 * G) / d, -(L / Lc - 1) / d};
}

}  // namespace

ChuteSolution solve_chute(const ChuteProblem& p, int points) {
    if (points < 8) throw make_error("chute: points = ", points, " is below the allowed minimum 8");
    const int N = points - 1;
    const double b = p.half_width_d * p.d, A = p.coefficients.A, D = p.coefficients.D;
    const double tand = std::tan(p.wall_friction_deg * std::numbers::pi / 180);
    const double Lc = std::log((p.nu_inf - p.nu0) / (p.nu_inf - p.nu_center));
    const double Lw = std::log((p.nu_inf - p.nu0) / (p.nu_inf - p.nu_wall));
    const double Gw = G_of(p, p.nu_wall);
    const double K2 = 1.0 / (2 * A * p.d * p.d);

    // Mesh graded toward the wall: eta = b - y = b sinh(alpha (1 - t))/sinh(alpha); the wall
    // spacing is about d/4 at 100 points and halves with the point count.
    const double hw = std::min(b / N, 0.25 * p.d * 100.0 / N);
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
    Eigen::VectorXd X(n);
    double a = p.rho_s * p.nu_center * p.g * b / tand;
    auto s_wall = [&](double aa, double& ds_da) {
        const double Tw = aa * (1 - Lw / Lc) / (p.rho_s * p.nu_wall * (1 + 2 * Gw));
        const double sw = std::sqrt(Tw);
        ds_da = sw / (2 * aa);
        return sw;
    };
    double dsw;
    const double sw0 = s_wall(a, dsw);
    for (int i = 0; i <= N; ++i) {
        X[i] = sw0 * std::pow(y[i] / b, 4);
        X[iS + i] = p.g * p.rho_s * p.nu_center * y[i];
    }
    X[ia] = a;

    std::vector<Nu> nu(N + 1);
    std::vector<Mode> md(N + 1);
    auto residual = [&](const Eigen::VectorXd& Z, Eigen::VectorXd& R, std::vector<Eigen::Triplet<double>>* J) {
        const double aa = Z[ia];
        for (int i = 0; i <= N; ++i) {
            nu[i] = solve_nu(p, aa, Lc, Z[i] * Z[i], nu[i].nu > 0 ? nu[i].nu : p.nu_center);
            md[i] = mode(p, nu[i].nu);
        }
        R.setZero(n);
        auto add = [&](int r, int c, double v) {
            if (J) J->emplace_back(r, c, v);
        };
        R[0] = Z[0];
        add(0, 0, 1);
        for (int i = 1; i < N; ++i) {
            // ((w s')')_i - beta_i s_i K2 (D - S_i^2/(a^2 A)), w at the half nodes by averaging.
            const double hm = h[i - 1], hp = h[i], q = 2 / (hm + hp);
            const double wp = 0.5 * (md[i].w + md[i + 1].w), wm = 0.5 * (md[i].w + md[i - 1].w);
            const double gp = (Z[i + 1] - Z[i]) / hp, gm = (Z[i] - Z[i - 1]) / hm;
            const double S = Z[iS + i], bracket = D - S * S / (aa * aa * A), c = md[i].beta * K2 * bracket;
            R[i] = q * (wp * gp - wm * gm) - c * Z[i];
            // Through nu(s^2, a): w at i-1, i, i+1 and beta at i.
            auto dnu_ds = [&](int j) { return nu[j].dnu_dT * 2 * Z[j]; };
            add(i, i - 1, q * wm / hm + q * (-0.5 * md[i - 1].dw * dnu_ds(i - 1) * gm));
            add(i, i + 1, q * wp / hp + q * (0.5 * md[i + 1].dw * dnu_ds(i + 1) * gp));
            add(i, i,
                -q * wp / hp - q * wm / hm - c +
                    q * 0.5 * md[i].dw * dnu_ds(i) * (gp - gm) - md[i].dbeta * dnu_ds(i) * K2 * bracket * Z[i]);
            add(i, iS + i, md[i].beta * K2 * 2 * Z[i] * S / (aa * aa * A));
            const double dw_da_p = 0.5 * (md[i].dw * nu[i].dnu_da + md[i + 1].dw * nu[i + 1].dnu_da);
            const double dw_da_m = 0.5 * (md[i].dw * nu[i].dnu_da + md[i - 1].dw * nu[i - 1].dnu_da);
            add(i, ia,
                q * (dw_da_p * gp - dw_da_m * gm) - Z[i] * md[i].beta * K2 * 2 * S * S / (aa * aa * aa * A) -
                    Z[i] * md[i].dbeta * nu[i].dnu_da * K2 * bracket);
        }
        const double sw = s_wall(aa, dsw);
        R[N] = Z[N] - sw;
        add(N, N, 1);
        add(N, ia, -dsw);
        R[iS] = Z[iS];
        add(iS, iS, 1);
        for (int i = 1; i <= N; ++i) {
            const double f = p.g * p.rho_s * h[i - 1] / 2;
            R[iS + i] = Z[iS + i] - Z[iS + i - 1] - f * (nu[i - 1].nu + nu[i].nu);
            add(iS + i, iS + i, 1);
            add(iS + i, iS + i - 1, -1);
            add(iS + i, i - 1, -f * nu[i - 1].dnu_dT * 2 * Z[i - 1]);
            add(iS + i, i, -f * nu[i].dnu_dT * 2 * Z[i]);
            add(iS + i, ia, -f * (nu[i - 1].dnu_da + nu[i].dnu_da));
        }
        R[ia] = Z[iS + N] - aa * tand;
        add(ia, iS + N, 1);
        add(ia, ia, -tand);
    };
    // Scaled residual: each equation over its own size.
    auto scaled = [&](const Eigen::VectorXd& R, const Eigen::VectorXd& Z) {
        const double sc = std::max(Z[N], 1e-300), Sc = std::max(Z[iS + N], 1e-300);
        double m = std::fabs(R[0]) / sc;
        for (int i = 1; i < N; ++i) m = std::max(m, std::fabs(R[i]) * h[i - 1] * h[i] / sc);
        m = std::max(m, std::fabs(R[N]) / sc);
        for (int i = 0; i <= N; ++i) m = std::max(m, std::fabs(R[iS + i]) / Sc);
        return std::max(m, std::fabs(R[ia]) / Sc);
    };

    ChuteSolution out;
    Eigen::VectorXd R(n), R2(n);
    std::vector<Eigen::Triplet<double>> trip;
    double res = 0;
    int it = 0;
    // The sparsity pattern never changes: order and analyse it once, factorise per iteration.
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    bool analysed = false;
    for (; it < 60; ++it) {
        trip.clear();
        residual(X, R, &trip);
        res = scaled(R, X);
        if (res < 1e-13) break;
        Eigen::SparseMatrix<double> Jm(n, n);
        Jm.setFromTriplets(trip.begin(), trip.end());
        if (!analysed) lu.analyzePattern(Jm), analysed = true;
        lu.factorize(Jm);
        if (lu.info() != Eigen::Success) throw make_error("chute: the Newton matrix is singular at iteration ", it);
        const Eigen::VectorXd dX = lu.solve(-R);
        // Damped step: halve until the scaled residual falls (and every nu stays in the domain).
        double lambda = 1;
        for (int k = 0; k < 30; ++k, lambda *= 0.5) {
            Eigen::VectorXd Z = X + lambda * dX;
            if (!(Z[ia] > 0)) continue;
            for (int i = 1; i <= N; ++i) Z[i] = std::fabs(Z[i]);
            try {
                residual(Z, R2, nullptr);
            } catch (const Error&) {
                continue;
            }
            if (scaled(R2, Z) < res || k == 29) {
                X = Z;
                break;
            }
        }
    }
    if (!(res < 1e-10))
        throw make_error("chute: Newton did not converge in ", it, " iterations (scaled residual ", res, ") at b/d = ",
                         p.half_width_d, ", nu_wall = ", p.nu_wall, "; no profile returned");
    out.iterations = it;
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
