// The chute solver core (§4): an independent GSL shooting solution of the same equations, the
// designed second-order grid convergence, the centreline and wall conditions, and a(nu, T) = a
// across the channel by the closures.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../common/TestSupport.hpp"
#include "granflow/Closures.hpp"
#include "granflow/ExactCoefficients.hpp"
#include "granflow/solvers/ChuteSolver.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

ChuteProblem paper(double b_over_d) {
    ChuteProblem p;
    p.coefficients = exact_coefficients(20.0).value;
    p.half_width_d = b_over_d;
    return p;
}

// nu from a(nu, T) = a by bisection, with the closures' own (2.43)-(2.46): independent of the solver's Newton.
double nu_of(const ChuteProblem& p, double a, double a0, double T) {
    double lo = p.nu0, hi = p.nu_inf - 1e-15;
    for (int i = 0; i < 200; ++i) {
        const double m = 0.5 * (lo + hi);
        const double f = closures::a(closures::a_v(m, p.nu0, p.nu_inf, a0),
                                     closures::a_T(m, T, p.rho_s, closures::G_savage(m, p.nu_inf))) - a;
        (f > 0 ? hi : lo) = m;
    }
    return 0.5 * (lo + hi);
}

struct Shot {
    const ChuteProblem* p;
    double a, a0;
};

// y' = (s, s', S): s'' = beta^2 s (D - S^2/(a^2 A))/(2 kappa A d^2), S' = g rho_s nu.
int rhs(double, const double z[], double f[], void* data) {
    const auto& w = *static_cast<Shot*>(data);
    const auto& p = *w.p;
    const double A = p.coefficients.A, D = p.coefficients.D;
    f[0] = z[1];
    f[1] = p.beta * p.beta * z[0] * (D - z[2] * z[2] / (w.a * w.a * A)) / (2 * p.kappa * A * p.d * p.d);
    f[2] = p.g * p.rho_s * nu_of(p, w.a, w.a0, z[0] * z[0]);
    return GSL_SUCCESS;
}

// Shoots from the centre with s(0) = 0, s'(0) = slope; returns (s, S) at the wall.
std::pair<double, double> shoot(const ChuteProblem& p, double a, double slope) {
    const double Lc = std::log((p.nu_inf - p.nu0) / (p.nu_inf - p.nu_center));
    Shot w{&p, a, a / Lc};
    gsl_odeiv2_system sys{rhs, nullptr, 3, &w};
    gsl_odeiv2_driver* drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6 * p.d, 1e-13, 1e-13);
    double y = 0, z[3] = {0, slope, 0};
    gsl_odeiv2_driver_apply(drv, &y, p.half_width_d * p.d, z);
    gsl_odeiv2_driver_free(drv);
    return {z[0], z[2]};
}

}  // namespace

TEST(ChuteSolver, AgreesWithGslShootingAtSmallWidth) {
    // b = 10 d, where shooting is still well conditioned: with the solver's a, shoot on s'(0) to
    // hit s(b) = sqrt(T_w); then the profile's other wall condition (4.9) S(b) = a tan(delta) and
    // the centre velocity must agree.
    const ChuteProblem p = paper(10);
    const ChuteSolution fd = solve_chute(p, 800);
    double lo = 0, hi = 10 * fd.s.back() / (p.half_width_d * p.d);
    for (int i = 0; i < 80; ++i) {
        const double m = 0.5 * (lo + hi);
        (shoot(p, fd.a, m).first > fd.s.back() ? hi : lo) = m;
    }
    const auto [sb, Sb] = shoot(p, fd.a, 0.5 * (lo + hi));
    EXPECT_NEAR(sb, fd.s.back(), 1e-9 * fd.s.back());
    const double tand = std::tan(p.wall_friction_deg * std::numbers::pi / 180);
    EXPECT_NEAR(Sb, fd.a * tand, 1e-5 * fd.a * tand);  // FD error O(h^2) at 800 points
}

TEST(ChuteSolver, SecondOrderGridConvergence) {
    const ChuteProblem p = paper(20);
    const double ref = solve_chute(p, 3200).u_minus_us.front();
    std::vector<double> n, err;
    for (int k : {50, 100, 200, 400}) {
        n.push_back(1.0 / k);
        err.push_back(std::fabs(solve_chute(p, k).u_minus_us.front() - ref));
    }
    EXPECT_NEAR(test::loglog_slope(n, err), 2.0, 0.25);
}

TEST(ChuteSolver, CentrelineWallAndUniformYieldSize) {
    for (double b : {10.0, 40.0, 1000.0}) {
        const ChuteProblem p = paper(b);
        const auto s = solve_chute(p, 400);
        EXPECT_LE(s.iterations, 20);
        EXPECT_LE(s.T.front(), 1e-20 * s.T_wall);          // T(0) = 0, to the rounding of the Newton solve
        EXPECT_NEAR(s.nu.front(), p.nu_center, 1e-12);      // nu(0) = nu_c
        EXPECT_EQ(s.S.front(), 0.0);                        // sigma_xy(0) = 0: u'(0) = 0 by (4.7)
        EXPECT_NEAR(s.nu.back(), p.nu_wall, 1e-9);          // the wall state
        const double tand = std::tan(p.wall_friction_deg * std::numbers::pi / 180);
        EXPECT_NEAR(s.S.back(), s.a * tand, 1e-9 * s.a);     // (4.9)
        EXPECT_NEAR(s.a, s.nu_mean * p.rho_s * p.g * b * p.d / tand, 1e-3 * s.a);  // (4.10), trapezoid mean
        // a(nu, T) = a at every node, by the closures (4.8).
        for (std::size_t i = 0; i < s.y.size(); i += 37)
            EXPECT_NEAR(nu_of(p, s.a, s.a0, s.T[i]), s.nu[i], 1e-10) << "b " << b << " node " << i;
        // The plug: u - u_s grows monotonically from the wall to the centre.
        for (std::size_t i = 1; i < s.y.size(); ++i) EXPECT_GE(s.u_minus_us[i - 1], s.u_minus_us[i]);
    }
}

TEST(ChuteSolver, RefusesTooFewPoints) { EXPECT_THROW(solve_chute(paper(10), 5), Error); }
