#include "ChuteGrid.hpp"

#include "granflow/numerics/Roots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace granflow::solvers::chute {

double decay_length(const ChuteProblem& p, const Model& m) {
    const double G = m.G(p.nu_center_estimate()), beta = m.beta_of_G(G), w = m.kappa_of_G(G) / beta;
    return p.material.d * std::sqrt(2 * w * beta * p.coefficients.A / (beta * beta * p.coefficients.D));  // w beta = kappa
}

double grading(double r) {
    // m/sinh(m) falls from 1 to 0: the root of r - m/sinh(m), increasing in m.
    return numerics::bisect([r](double m) { return r - m / std::sinh(m); }, 1e-6, 50);
}

Grid graded_grid(double b, int points, double alpha) {
    const int N = points - 1;
    Grid g;
    g.alpha = alpha;
    g.y.resize(N + 1), g.h.resize(N);
    g.dy.resize(N + 1);
    for (int i = 0; i <= N; ++i) {
        const double t = double(i) / N;
        g.y[i] = alpha > 0 ? b * (1 - std::sinh(alpha * (1 - t)) / std::sinh(alpha)) : b * t;
        // y = b (1 - sinh(alpha (1 - i/N))/sinh(alpha)): dy/di = (b alpha/N) cosh(.)/sinh(alpha).
        g.dy[i] = alpha > 0 ? b * alpha / N * std::cosh(alpha * (1 - t)) / std::sinh(alpha) : b / N;
    }
    g.y[0] = 0, g.y[N] = b;
    for (int i = 0; i < N; ++i) g.h[i] = g.y[i + 1] - g.y[i];
    return g;
}

double log_grading(double b, double L) {
    if (!(b > kLogWall * L)) return 0;
    return b / (L * (kLogWall - std::log1p(b / L)));
}

Grid log_graded_grid(double b, int points, double L, double c) {
    const int N = points - 1;
    Grid g;
    g.c = c;
    g.y.resize(N + 1), g.h.resize(N), g.dy.resize(N + 1);
    const double X = b + c * L * std::log1p(b / L);
    double v = std::log1p(X / L), v1 = v;
    for (int i = 0; i <= N; ++i) {
        // eta = L (e^v - 1) with L (e^v - 1) + c L v = xi: convex and increasing in v, so Newton
        // from above falls monotonically, and from below its first step lands above. It starts
        // from the line through the two previous nodes' v (at the centre from ln(1 + X/L)).
        const double xi = X * (N - i) / N;
        const double v0 = v;
        if (i >= 2) v = std::max(0.0, 2 * v - v1);
        v1 = v0;
        for (int k = 0; k < 100; ++k) {
            const double ev = std::exp(v), dv = (L * (ev - 1) + c * L * v - xi) / (L * (ev + c));
            v -= dv;
            if (!(std::fabs(dv) > 1e-15 * v)) break;
        }
        const double eta = i == N ? 0.0 : L * std::expm1(v);
        g.y[i] = b - eta;
        // xi = X (1 - i/N): dy/di = (X/N)/xi'(eta), with xi' = 1 + c L/(L + eta).
        g.dy[i] = X / N / (1 + c * L / (L + eta));
    }
    g.y[0] = 0, g.y[N] = b;
    for (int i = 0; i < N; ++i) g.h[i] = g.y[i + 1] - g.y[i];
    return g;
}

namespace {

// The six Lagrange weights at offset t from the stencil's first node (nodes at 0 .. 5).
std::array<double, 6> weights6(double t) {
    std::array<double, 6> w{};
    for (int j = 0; j < 6; ++j) {
        double v = 1;
        for (int k = 0; k < 6; ++k)
            if (k != j) v *= (t - k) / (j - k);
        w[j] = v;
    }
    return w;
}

}  // namespace

double lagrange6(const std::vector<double>& f, std::size_t j0, double t) {
    const auto w = weights6(t);
    double v = 0;
    for (int j = 0; j < 6; ++j) v += w[j] * f[j0 + j];
    return v;
}

double at_midpoint(const std::vector<double>& f, std::size_t i) {
    const std::size_t n = f.size();
    if (n < 6) return 0.5 * (f[i] + f[i + 1]);
    // The weights at o + 1/2 for the stencil place o = 0 .. 4 (o = 2 inside: (3, -25, 150, 150,
    // -25, 3)/256), computed once.
    static const std::array<std::array<double, 6>, 5> w = [] {
        std::array<std::array<double, 6>, 5> r{};
        for (int o = 0; o < 5; ++o) r[o] = weights6(o + 0.5);
        return r;
    }();
    const std::size_t j0 = stencil_start(i, n, 6);
    const auto& c = w[i - j0];
    double v = 0;
    for (int j = 0; j < 6; ++j) v += c[j] * f[j0 + j];
    return v;
}

double node_slope(const std::vector<double>& y, const std::vector<double>& f, std::size_t i, std::size_t j0,
                  std::size_t m) {
    double d = 0;
    for (std::size_t j = j0; j < j0 + m; ++j) {
        double w = j == i ? 0.0 : 1.0;  // l_j'(y_i)
        for (std::size_t k = j0; k < j0 + m; ++k) {
            if (k == j) continue;
            if (j == i) w += 1 / (y[i] - y[k]);
            else w *= (k == i ? 1.0 : y[i] - y[k]) / (y[j] - y[k]);
        }
        d += w * f[j];
    }
    return d;
}

double wall_length(const ChuteProblem& p, const Model& m) {
    if (!p.full_average) return std::numeric_limits<double>::infinity();
    const double tand = p.tan_delta();
    const ShearClosure sc = p.shear_closure();
    const double yield_gap = p.b() * (sc.yield_ratio() - tand) / tand;  // where the deficit doubles
    const double G = m.G(p.chute.nu_wall), beta = m.beta_of_G(G), kappa = m.kappa_of_G(G);
    const double B = std::fabs(sc.at_ratio(tand).B);
    return std::min(yield_gap, p.material.d * std::sqrt(2 * kappa * p.coefficients.A / (beta * beta * B)));
}

Grid chute_grid(const ChuteProblem& p, const Model& m, int points) {
    // The wall spacing hw = eta_1 ~ b alpha/(N sinh(alpha)): alpha/sinh(alpha) = N hw/b, where
    // N hw = 25 L does not depend on N.
    const int N = points - 1;
    const double b = p.b();
    const double L = std::min({p.material.d, decay_length(p, m), wall_length(p, m)});
    if (p.full_average) {
        // At most e^(K - 5) between b and the map's L, so that c = b/(L (K - ln(1 + b/L))) stays
        // finite (a wall within 1e-11 of yield has a gap below 1e-10 b).
        const double Lm = std::max(L, b / std::expm1(kLogWall - 5));
        return log_graded_grid(b, points, Lm, log_grading(b, Lm));
    }
    const double hw = std::min(b / N, 0.25 * L * 100.0 / N);
    return graded_grid(b, points, N * hw / b < 1 ? grading(N * hw / b) : 0.0);
}

}  // namespace granflow::solvers::chute
