#pragma once
// GSL rk8pd shooting of the chute's ODEs from the centre, for the tests that check the
// finite-difference solver against it (first order and full average): nu from a(nu, T) = a by
// bisection with the closures' own (2.43)-(2.46), independent of the solver's Newton.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <cmath>
#include <utility>

#include "granflow/closures/Closures.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

namespace granflow::test {

inline double nu_of(const solvers::ChuteProblem& p, double a, double a0, double T) {
    const Material& mt = p.material;
    double lo = mt.nu0, hi = mt.nu_inf - 1e-15;
    for (int i = 0; i < 200; ++i) {
        const double x = 0.5 * (lo + hi);
        const double f = closures::a(closures::a_v(x, mt.nu0, mt.nu_inf, a0),
                                     closures::a_T(x, T, mt.rho_s, closures::G_savage(x, mt.nu_inf))) - a;
        (f > 0 ? hi : lo) = x;
    }
    return 0.5 * (lo + hi);
}

/// What a right-hand side gets: the problem, a and a0 = a/L_c.
struct Shot {
    const solvers::ChuteProblem* p;
    double a, a0;
};

/// Shoots (s, s', S) from the centre with s(0) = 0, s'(0) = slope, S(0) = 0 to the wall with
/// `rhs` (its data a Shot*); returns (s, S) at the wall.
inline std::pair<double, double> shoot(const solvers::ChuteProblem& p, double a, double slope,
                                       int (*rhs)(double, const double[], double[], void*), double tol) {
    const double Lc = std::log((p.material.nu_inf - p.material.nu0) / (p.material.nu_inf - p.chute.nu_center));
    Shot w{&p, a, a / Lc};
    gsl_odeiv2_system sys{rhs, nullptr, 3, &w};
    gsl_odeiv2_driver* drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6 * p.material.d, tol, tol);
    double y = 0, z[3] = {0, slope, 0};
    gsl_odeiv2_driver_apply(drv, &y, p.b(), z);
    gsl_odeiv2_driver_free(drv);
    return {z[0], z[2]};
}

/// The shot whose s(b) is s_wall: bisection on s'(0) in [0, slope_max], `steps` halvings;
/// returns (s, S) at the wall of that shot.
inline std::pair<double, double> shoot_to_wall(const solvers::ChuteProblem& p, double a, double s_wall,
                                               double slope_max, int steps,
                                               int (*rhs)(double, const double[], double[], void*), double tol) {
    double lo = 0, hi = slope_max;
    for (int i = 0; i < steps; ++i) {
        const double x = 0.5 * (lo + hi);
        (shoot(p, a, x, rhs, tol).first > s_wall ? hi : lo) = x;
    }
    return shoot(p, a, 0.5 * (lo + hi), rhs, tol);
}

}  // namespace granflow::test
