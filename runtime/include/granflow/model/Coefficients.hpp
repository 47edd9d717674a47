#pragma once
// The dimensionless coefficients of Savage (1998) §2.2 that depend on phi only.
//   mu   = a A / eps        (2.37), simple-shear mode, from <sigma_xy> = 2 mu <e_xy>
//   mu_n = a A_normal / eps       pure-shear mode, from <sigma_xx - sigma_yy> = 2 mu_n <e_xx - e_yy>
//   zeta = a B / eps        (2.37), from d<s_xx>/d<e_xx> + d<s_xx>/d<e_yy> = 2 zeta
//   gamma = a eps D         (2.39), gamma = <sigma'_ij e'_ij>, full double contraction
// The Gaussian model treats e_xx, e_yy, e_xy as independent (NOTES 4), so A != A_normal.
#include <array>
#include <cstddef>

namespace granflow {

struct Coefficients {
    double A = 0;         ///< shear-viscosity coefficient (simple-shear mode) [-]
    double A_normal = 0;  ///< pure-shear (normal-stress-difference) coefficient [-]
    double B = 0;         ///< bulk coefficient zeta*eps/a [-]
    double D = 0;         ///< dissipation coefficient gamma/(a eps) [-]

    double zeta_over_mu() const { return B / A; }
    /// (3.5) Savage 1998: sigma_xy / sigma_yy in simple shear = (A D)^(1/2).
    double stress_ratio() const;
};

/// Errors of the derived quantities zeta/mu = B/A and (A D)^(1/2).
struct DerivedErrors {
    double zeta_over_mu = 0;
    double stress_ratio = 0;
};
/// First-order worst-case propagation of absolute error bounds: |rB| + |rA|, (|rA| + |rD|)/2.
DerivedErrors propagate_bound(const Coefficients& value, const Coefficients& error);

/// First-order response d<sigma_i>/d<e_k> at <e> -> 0, i,k in (xx, yy, xy), row-major,
/// in units of a/eps. In the model it is [[A_n+B, B-A_n, 0], [B-A_n, A_n+B, 0], [0, 0, 2A]].
using Jacobian = std::array<double, 9>;
Jacobian jacobian_from(const Coefficients& c);
/// The error bound of jacobian_from() given the coefficients' error bounds (zero entries exact).
Jacobian jacobian_error_from(const Coefficients& error);

/// Index of (i,k) in a row-major Jacobian.
constexpr std::size_t jidx(std::size_t i, std::size_t k) { return 3 * i + k; }

}  // namespace granflow
