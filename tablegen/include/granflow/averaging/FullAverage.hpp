#pragma once
// The Gaussian average (2.32) Savage 1998 in full, at a finite mean strain rate (issue 13;
// derivation in docs/full-average.md). With m = <e>/eps over (e_xx, e_yy, e_xy), z ~ N(0, I_3)
// (NOTES 4) and g = sigma/a + delta, the homogeneous part of (2.29):
//
//   H_ij(phi, m)    = E[g_ij(m + z)],        <sigma_ij> = a (H_ij - delta_ij)        (2.32)
//   E_Delta(phi, m) = E[Delta(m + z)]        = <Delta>/eps, Delta of (2.30)
//   gamma/(a eps)   = E_Delta - H:m,         H:m = H_xx m_xx + H_yy m_yy + 2 H_xy m_xy   (2.39)
//                   = E[div g(m + z)]        (Stein's lemma; integrated so, it never cancels)
//
// the first form being <sigma':e'> = <sigma:e> - <sigma>:<e> with sigma:e = -a e_kk + a Delta.
// Limits (tests/tablegen/test_full_average.cpp): m -> 0 along e_xy, H_xy = 2 A m + O(m^3) and
// E_Delta = D + 2 A m^2 + O(m^4); m -> infinity along e_xy, H_xy = sin(phi) - (1 + sin^2 phi) /
// (4 sin(phi) m^2) + O(m^-4) and E_Delta = 2 m sin(phi) + (1 + sin^2 phi)/(2 sin(phi) m) + ....
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "granflow/averaging/GaussianAverage.hpp"

namespace granflow::tablegen {

/// A mean strain rate in units of the fluctuation eps = beta T^(1/2)/d (2.48) [-].
struct MeanStrainRate {
    double xx = 0, yy = 0, xy = 0;
};

/// One case of the full average: the friction angle [deg] and the mean.
struct FullAveragePoint {
    double phi_deg = 0;
    MeanStrainRate mean;
};

struct FullAverage {
    FullAveragePoint point;
    Method method = Method::Cubature;
    std::array<double, 3> H{};        ///< H_xx, H_yy, H_xy [-]; <sigma_ij>/a = H_ij - delta_ij
    std::array<double, 3> H_error{};  ///< cubature: error bound; Monte Carlo, Sobol: one standard error
    double E_Delta = 0, E_Delta_error = 0;          ///< <Delta>/eps [-]
    double dissipation = 0, dissipation_error = 0;  ///< gamma/(a eps) = E_Delta - H:m [-], > 0
    /// sin(phi) - H_xy, the distance from yield, integrated as such (a positive integrand), so it
    /// keeps its relative accuracy where H_xy -> sin(phi); Monte Carlo: from the same samples.
    double H_xy_deficit = 0, H_xy_deficit_error = 0;
    std::size_t evaluations = 0;  ///< integrand evaluations or samples
    bool converged = true;        ///< cubature: every component met rel_tol within the budget
};

/// Batch: the full average at each point, in the order given, by cubature (radius in closed form,
/// graded sphere; options.cubature: rel_tol, max_evaluations per point, abs_tol unused), Monte
/// Carlo or randomly shifted Sobol points (options.montecarlo). Runs in parallel over points.
/// Cubature accuracy: E_Delta to rel_tol relative to itself; each H_ij to rel_tol relative to the
/// size of its integrand's parts (|H_ij| itself where the integrand has one sign, as H_xy along
/// e_xy; where it changes sign, to the size of what cancels), and never finer than 1e-3 of the
/// largest component's size (H_xx, H_yy along e_xy, which vanish by symmetry).
/// A BadInput names phi_deg, a mean component (finite, |m| <= 1e8) or the method (not exact).
std::vector<FullAverage> full_average(std::span<const FullAveragePoint> points, Method method,
                                      const EstimateOptions& options = {});

/// The shifted radial integrals of the cubature, K_n(t) = exp(-(M^2 - t^2)/2) I_n(t) with
/// I_n(t) = int_0^inf r^n exp(-(r - t)^2/2) dr, t = u.m, M = |m|, in the odd and even parts over
/// u -> -u that the hemisphere needs (closed forms in erf and exp, docs/full-average.md §2):
///   odd2  = K_2(t) - K_2(-t),  even3 = K_3(t) + K_3(-t),  even1 = K_1(t) + K_1(-t).
/// perp2 = M^2 - t^2 = |u x m|^2 >= 0, which the caller computes without cancellation.
struct RadialParts {
    double odd2, even3, even1;
};
RadialParts radial_parts(double t, double perp2, double M);

}  // namespace granflow::tablegen

namespace granflow::tablegen {

/// Simple shear (§3) with the full average: production equals dissipation exactly,
///   sigma_xy du/dy = gamma  <=>  2 H_xy(m) m = gamma/(a eps)  <=>  4 H_xy(m) m = E_Delta(m),
/// which fixes m whatever nu, the shear rate or beta (as (3.2) does in first order, where it gives
/// m = (D/A)^(1/2)/2). The stress ratio is then H_xy(m) (sigma_yy = -a).
struct ShearBalance {
    double phi_deg = 0;
    double m = 0, m_error = 0;                        ///< the root, and its bound from the cubature's
    double stress_ratio = 0, stress_ratio_error = 0;  ///< H_xy(m) = sigma_xy / (-sigma_yy)
    double E_Delta = 0;                               ///< at the root
    std::size_t evaluations = 0;
};

/// Batch over phi [deg]: the root by Brent's method (GSL) on [1e-3, 1e3], each value by cubature
/// at options.cubature.rel_tol. Runs in parallel over phi.
std::vector<ShearBalance> shear_balance(std::span<const double> phi_deg, const EstimateOptions& options = {});

}  // namespace granflow::tablegen
