// The chute's mesh (solvers/src/problems/chute/ChuteGrid): the decay length it follows, the grading alpha from
// alpha/sinh(alpha) = 25 L/b, the wall spacing against the formula, and nesting: the mesh on
// 2N + 1 points halves every interval of the one on N + 1.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../../solvers/src/problems/chute/ChuteGrid.hpp"
#include "granflow/closures/Closures.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"

using namespace granflow;
using namespace granflow::solvers;
using namespace granflow::solvers::chute;

namespace {

ChuteProblem problem(double b_over_d, double phi = 20, double delta = 18.88) {
    ChuteProblem p;
    p.material.phi_deg = phi;
    p.coefficients = exact_coefficients(phi).value;
    p.chute.half_width_d = b_over_d;
    p.chute.wall_friction_deg = delta;
    return p;
}

// alpha with alpha/sinh(alpha) = r by Newton's method in log(alpha), independent of grading()'s bisection.
double alpha_of(double r) {
    double x = std::log(3.0);
    for (int i = 0; i < 100; ++i) {
        const double a = std::exp(x), f = std::log(a / std::sinh(a)) - std::log(r);
        const double df = 1 - a / std::tanh(a);  // d/dx of log(a/sinh(a)) at a = e^x
        x -= f / df;
    }
    return std::exp(x);
}

}  // namespace

TEST(ChuteGrid, DecayLengthIsTheCoresFormula) {
    // l = d (2 kappa A/(beta^2 D))^(1/2): 2.6 d in the paper's case (beta = 1/4, k/mu = 4).
    const ChuteProblem p = problem(10);
    const Model m = p.closure_model();
    const double A = p.coefficients.A, D = p.coefficients.D, d = p.material.d;
    EXPECT_NEAR(decay_length(p, m), d * std::sqrt(2 * 4 * A / (0.0625 * D)), 1e-14 * d);
    EXPECT_NEAR(decay_length(p, m) / d, 2.62, 0.01);
    // With beta per (2.52) and k/mu per (2.53) at nu_c.
    ChuteProblem k = p;
    k.model.beta_mode = ModelOptions::Beta::Kinetic;
    k.model.conductivity_mode = ModelOptions::Conductivity::Kinetic;
    const double G = closures::G_savage(k.chute.nu_center, k.material.nu_inf);
    const double beta = closures::beta_kinetic(G, A), kappa = closures::kappa_kinetic(G);
    EXPECT_NEAR(decay_length(k, k.closure_model()), d * std::sqrt(2 * kappa * A / (beta * beta * D)), 1e-13 * d);
}

TEST(ChuteGrid, GradingSolvesItsEquation) {
    for (double r : {1e-4, 1e-2, 0.1, 0.5, 0.9, 0.999}) {
        const double alpha = grading(r);
        EXPECT_NEAR(alpha / std::sinh(alpha), r, 1e-13 * r) << r;
        EXPECT_NEAR(alpha, alpha_of(r), 1e-11 * alpha) << r;
    }
}

TEST(ChuteGrid, NarrowChannelsAreUniform) {
    // 25 L >= b: the sinh map is not needed (b = 10d, L = d).
    const ChuteProblem p = problem(10);
    const Grid g = chute_grid(p, p.closure_model(), 101);
    EXPECT_EQ(g.alpha, 0.0);
    ASSERT_EQ(g.y.size(), 101u);
    EXPECT_EQ(g.y.front(), 0.0);
    EXPECT_EQ(g.y.back(), p.b());
    for (double h : g.h) EXPECT_NEAR(h, p.b() / 100, 1e-15 * p.b());
}

TEST(ChuteGrid, WallSpacingMatchesTheFormula) {
    // eta_1 = b sinh(alpha/N)/sinh(alpha) with alpha/sinh(alpha) = 25 L/b, L = min(d, l): about
    // L/4 at N = 100, halving with N. k/mu = 0.05 has l = 0.29 d (first order needs phi > 18.414
    // deg, where l >= 2.5 d at the paper's k/mu = 4).
    struct Case {
        double b, phi, delta, kappa;
    };
    for (const Case c : {Case{40, 20, 18.88, 4}, Case{1000, 20, 18.88, 4}, Case{10, 20, 18.88, 0.05}}) {
        ChuteProblem p = problem(c.b, c.phi, c.delta);
        p.model.kappa = c.kappa;
        const Model m = p.closure_model();
        const double L = std::min(p.material.d, decay_length(p, m)), alpha = alpha_of(25 * L / p.b());
        if (c.kappa < 1) {
            EXPECT_LT(decay_length(p, m), 0.3 * p.material.d);
        }
        for (int N : {100, 200, 400, 1600}) {
            const Grid g = chute_grid(p, m, N + 1);
            EXPECT_NEAR(g.alpha, alpha, 1e-10 * alpha) << c.b << " " << N;
            const double wall = g.y[N] - g.y[N - 1];
            EXPECT_NEAR(wall, p.b() * std::sinh(alpha / N) / std::sinh(alpha), 1e-10 * wall) << c.b << " " << N;
            EXPECT_NEAR(wall / (0.25 * L * 100 / N), 1.0, alpha * alpha / (5.0 * N * N)) << c.b << " " << N;
            for (int i = 1; i < N; ++i) ASSERT_LT(g.h[i], g.h[i - 1]) << "spacing falls toward the wall";
        }
    }
}

TEST(ChuteGrid, DoublingTheIntervalsHalvesEveryOne) {
    for (double b : {10.0, 40.0, 1000.0}) {
        const ChuteProblem p = problem(b);
        const Model m = p.closure_model();
        const Grid c = chute_grid(p, m, 101), f = chute_grid(p, m, 201);
        ASSERT_EQ(f.h.size(), 2 * c.h.size());
        for (std::size_t i = 0; i < c.h.size(); ++i) {
            EXPECT_NEAR(f.y[2 * i], c.y[i], 1e-14 * p.b()) << b << " " << i;
            EXPECT_NEAR(f.h[2 * i] + f.h[2 * i + 1], c.h[i], 1e-13 * c.h[i]) << b << " " << i;
            // The halves are equal to first order in the interval (the map is smooth).
            EXPECT_NEAR(f.h[2 * i] / c.h[i], 0.5, 0.5 * c.alpha / 100 + 1e-12) << b << " " << i;
        }
    }
}

TEST(ChuteGrid, TheFullAverageGradesForTheYieldGapAtTheWall) {
    // With the full average the wall sits near yield: m = <e_xy>/eps changes by its own size over
    // b (sin(phi) - tan(delta))/tan(delta) from the wall (9.81e-4 d at the paper's delta), and the
    // log map follows that length: xi(eta) = eta + c L ln(1 + eta/L) is uniform in the node index,
    // c = b/(L (25 - ln(1 + b/L))), all written out here from the definitions.
    ChuteProblem p = problem(10);
    p.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    const Model m = p.closure_model();
    const double s = std::sin(20 * std::numbers::pi / 180), t = std::tan(18.88 * std::numbers::pi / 180);
    const double gap = p.b() * (s - t) / t, b = p.b();
    EXPECT_NEAR(gap / p.material.d, 9.81e-4, 0.01e-4);
    EXPECT_EQ(wall_length(p, m), gap);
    const double c = b / (gap * (25 - std::log1p(b / gap)));
    auto xi = [&](double eta) { return eta + c * gap * std::log1p(eta / gap); };
    for (int N : {100, 400}) {
        const Grid g = chute_grid(p, m, N + 1);
        EXPECT_NEAR(g.c, c, 1e-12 * c);
        ASSERT_EQ(g.y.size(), static_cast<std::size_t>(N + 1));
        for (int i = 0; i <= N; ++i)
            EXPECT_NEAR(xi(b - g.y[i]), xi(b) * (N - i) / N, 1e-13 * xi(b)) << N << " " << i;
        // Near the wall the spacing is 25 (gap + eta)/N to first order in it.
        for (int i : {N - 1, N - 5, N - 20}) {
            const double eta = b - g.y[i + 1], h = g.h[i];
            EXPECT_NEAR(h / (25.0 * (gap + eta) / N), 1.0, 0.2) << N << " " << i;
        }
        for (int i = 1; i < N; ++i) ASSERT_LT(g.h[i], g.h[i - 1]) << "spacing falls toward the wall";
    }
    // First order: no yield gap, the mesh is the paper's.
    EXPECT_TRUE(std::isinf(wall_length(problem(10), problem(10).closure_model())));
}

TEST(ChuteGrid, TheMapsDerivativeInTheNodeIndexMatchesItsNodes) {
    // dy/di at the nodes of the N-point mesh (the velocity quadrature's), against central
    // differences on the mesh with four times the intervals, whose nodes 4i +- 1 and 4i +- 2 are
    // the map at i +- 1/4 and i +- 1/2, Richardson-extrapolated (4 D(1/4) - D(1/2))/3 to fourth
    // order. For the sinh map (first order, b = 1000d), the uniform one (b = 10d) and the log
    // map (full average, b = 10d).
    ChuteProblem full = problem(10);
    full.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    for (const ChuteProblem& p : {problem(1000), problem(10), full}) {
        const Model m = p.closure_model();
        const int N = 100;
        const Grid g = chute_grid(p, m, N + 1), f = chute_grid(p, m, 4 * N + 1);
        for (int i = 1; i < N; ++i) {
            const int j = 4 * i;
            const double d1 = (4 * (f.y[j + 1] - f.y[j - 1]) / 0.5 - (f.y[j + 2] - f.y[j - 2])) / 3;
            EXPECT_NEAR(g.dy[i], d1, 1e-6 * std::fabs(g.dy[i])) << p.b() << " " << i;
        }
    }
}
