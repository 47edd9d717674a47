#pragma once
#include <cmath>
// The plastic law of Savage (1998) §2.2: the stress on the elliptical yield surface (2.25)
// reached by normality (2.27) from a strain rate e. Tension positive, e_ij per (2.26).
//
//   sigma_ij = -a delta_ij + (a/Delta) [ (2/e^2) e_ij + delta_ij (1 - 1/e^2) e_kk ]          (2.29)
//   Delta^2  = (e_xx^2 + e_yy^2)(1 + 1/e^2) + 4 e_xy^2/e^2 + 2 e_xx e_yy (1 - 1/e^2)         (2.30)
//
// The printed leading minus of (2.29) and the 4 e_xy/e^2 of (2.30) are typos (NOTES 1-3;
// derivation in docs/carlson-reduction.md §1). Equivalently, in the modes of the ellipse,
//   p + a = a e_kk/Delta,  (sigma_xx - sigma_yy)/2 = (a/Delta)(e_xx - e_yy)/e^2,
//   sigma_xy = (a/Delta) 2 e_xy/e^2,  Delta^2 = e_kk^2 + ((e_xx - e_yy)^2 + 4 e_xy^2)/e^2,
// which is how it is evaluated: small modes never come from differences of large stresses.

namespace granflow {

/// A 2-D symmetric strain rate (e_xx, e_yy, e_xy) [1/s].
struct StrainRate {
    double xx, yy, xy;
};

/// The plastic stress in units of a, split into the modes of the yield ellipse.
struct PlasticStress {
    double mean;   ///< (p + a)/a, p = (sigma_xx + sigma_yy)/2
    double diff;   ///< (sigma_xx - sigma_yy)/(2a)
    double shear;  ///< sigma_xy / a
    double xx() const { return -1.0 + mean + diff; }  ///< sigma_xx / a
    double yy() const { return -1.0 + mean - diff; }  ///< sigma_yy / a
};

/// Delta of (2.30) [1/s]; inv_e2 = 1/e^2 = sin^2(phi).
inline double plastic_delta(const StrainRate& e, double inv_e2) {
    const double k = e.xx + e.yy, g1 = e.xx - e.yy, g2 = 2.0 * e.xy;
    return std::sqrt(k * k + inv_e2 * (g1 * g1 + g2 * g2));
}

/// (2.29) Savage 1998: the stress on the yield surface for strain rate e (e != 0). Homogeneous of
/// degree 0 in e. inv_e2 = 1/e^2 = sin^2(phi).
inline PlasticStress plastic_stress(const StrainRate& e, double inv_e2) {
    const double r = 1.0 / plastic_delta(e, inv_e2);
    return {(e.xx + e.yy) * r, inv_e2 * (e.xx - e.yy) * r, 2.0 * inv_e2 * e.xy * r};
}

/// The yield function F of (2.25) in units of a^2, for a stress in units of a.
inline double yield_function(double sxx, double syy, double sxy, double e2) {
    const double p = 0.5 * (sxx + syy) + 1.0, q1 = 0.5 * (sxx - syy);
    return p * p + e2 * (q1 * q1 + sxy * sxy) - 1.0;
}

}  // namespace granflow
