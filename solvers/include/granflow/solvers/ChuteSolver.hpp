#pragma once
// Steady, fully developed flow down a rough vertical channel, Savage (1998) §4 — the solver core
// (issue 5 continues it: scenes, outputs, figures, the boundary-layer study).
//
// With s = sqrt(T), k = kappa mu, mu = a A d/(beta s), gamma = a beta s D/d, a uniform (4.8) and
// S(y) = g int_0^y rho dy (4.7), the energy equation (4.6) becomes (NOTES §4)
//     ((kappa/beta) s')' = beta s (D - S^2/(a^2 A)) / (2 A d^2),        S' = g rho_s nu,
// which for constant beta and kappa is s'' = beta^2 s (D - S^2/(a^2 A))/(2 kappa A d^2);
// on 0 <= y <= b (centre to wall), with nu(y) from a(nu, s^2) = a (2.47), and
//     s(0) = 0 (T(0) = 0: then T'(0) = 0 too),  S(0) = 0,
//     s(b) = sqrt(T_w), a(nu_w, T_w) = a,  a0 = a / log((nu_inf - nu0)/(nu_inf - nu_c)),
//     S(b) = rho_bar g b = a tan(delta)                                                  (4.9)-(4.10).
// Finite differences on a mesh graded toward the wall, all unknowns (s, S at the nodes, and a)
// solved together by Newton's method; the Newton matrix is bordered block tridiagonal (2x2
// blocks per node, a column and a row for a) and is solved in O(N) by block elimination.
#include <string>
#include <vector>

#include "granflow/Coefficients.hpp"

namespace granflow::solvers {

struct ChuteProblem {
    double phi_deg = 20;      ///< for the record; the coefficients come in `coefficients`
    Coefficients coefficients;
    double rho_s = 1000, d = 0.005, nu0 = 0.75, nu_inf = 0.9;  ///< [kg/m^3], [m], [-], [-]
    double half_width_d = 10;       ///< b/d
    double wall_friction_deg = 18.88;
    double nu_wall = 0.86, nu_center = 0.89;
    double g = 9.81;                ///< [m/s^2]
    double beta = 0.25, kappa = 4;  ///< constant beta and k/mu
    bool beta_kinetic = false;      ///< beta per (2.52) instead of the constant
    bool kappa_kinetic = false;     ///< k/mu per (2.53) instead of the constant
    bool jenkins = false;           ///< G per (2.45) instead of (2.46)
};

struct ChuteSolution {
    std::vector<double> y;          ///< from the centre, [m]
    std::vector<double> s, T, nu, S, u_minus_us;  ///< sqrt(T) [m/s], T [m^2/s^2], nu, S [Pa], u - u_s [m/s]
    double a = 0, a0 = 0, T_wall = 0, nu_mean = 0, dudy_wall = 0;
    int iterations = 0;             ///< Newton iterations, including a continuation solve's
    double residual = 0;            ///< max-norm of the discrete equations, scaled
};

/// Solves on `points` nodes (>= 8) graded toward the wall. Errors name what failed to converge.
/// `start`, a solve of the same problem on another mesh, is the initial guess (interpolated);
/// without one, more than 401 points start from a 201-point solve.
ChuteSolution solve_chute(const ChuteProblem& p, int points, const ChuteSolution* start = nullptr);

}  // namespace granflow::solvers
