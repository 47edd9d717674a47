#include "ChuteGrid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace granflow::solvers::chute {

double decay_length(const ChuteProblem& p, const Model& m) {
    const double G = m.G(p.chute.nu_center), beta = m.beta_of_G(G), w = m.kappa_of_G(G) / beta;
    return p.material.d * std::sqrt(2 * w * beta * p.coefficients.A / (beta * beta * p.coefficients.D));  // w beta = kappa
}

double grading(double r) {
    double lo = 1e-6, hi = 50;
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (lo + hi);
        (m / std::sinh(m) > r ? lo : hi) = m;
    }
    return 0.5 * (lo + hi);
}

Grid graded_grid(double b, int points, double alpha) {
    const int N = points - 1;
    Grid g;
    g.alpha = alpha;
    g.y.resize(N + 1), g.h.resize(N);
    for (int i = 0; i <= N; ++i) {
        const double t = double(i) / N;
        g.y[i] = alpha > 0 ? b * (1 - std::sinh(alpha * (1 - t)) / std::sinh(alpha)) : b * t;
    }
    g.y[0] = 0, g.y[N] = b;
    for (int i = 0; i < N; ++i) g.h[i] = g.y[i + 1] - g.y[i];
    return g;
}

double wall_length(const ChuteProblem& p, const Model& m) {
    if (!p.full_average) return std::numeric_limits<double>::infinity();
    const double tand = std::tan(p.chute.wall_friction_deg * std::numbers::pi / 180);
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
    const double hw = std::min(b / N, 0.25 * L * 100.0 / N);
    return graded_grid(b, points, N * hw / b < 1 ? grading(N * hw / b) : 0.0);
}

}  // namespace granflow::solvers::chute
