#pragma once
// The closure along e_xy that simple shear (§3) and the chute (§4) need, first order or full
// (issue 13; docs/full-average.md). With m = <e_xy>/eps [-] and the stress ratio
// h = |sigma_xy|/a [-] (the normal stresses stay -a):
//   first order (2.36)-(2.39):  h = 2 A m,      gamma/(a eps) = D;
//   full (2.32):                h = H_xy(m),    gamma/(a eps) = E_Delta(m) - 2 H_xy(m) m.
// The net dissipation per a eps is B = gamma/(a eps) - 2 h m (production sigma:<e> = 2 a h m eps,
// xy and yx both counted):
//   first order  B = D - 4 A m^2 = D - h^2/A;      full  B = E_Delta(m) - 4 H_xy(m) m.
// The chute's energy equation reads ((kappa/beta) s')' = beta s B/(2 A d^2) in both, and simple
// shear is B = 0. The paper's balance (4 A m^2 = D) is not the small-m limit of the full one
// (6 A m^2 = D), because E_Delta = D + 2 A m^2 + ...
#include <limits>
#include <optional>
#include <span>

#include "granflow/tables/FullAverageTable.hpp"

namespace granflow {

/// The closure at one stress ratio (or one m).
struct ShearPoint {
    double h = 0;      ///< |sigma_xy|/a, sign kept [-]
    double m = 0;      ///< <e_xy>/eps, with h's sign [-]
    double B = 0;      ///< net dissipation gamma/(a eps) - 2 h m [-]
    double dB_dh = 0;  ///< dB/dh at fixed phi [-]
    double dm_dh = 0;  ///< dm/dh = 1/(dH_xy/dm) [-]
    /// yield_ratio() - |h| to full relative precision (full: the table's sin(phi) - H_xy, which
    /// near yield keeps the digits h loses; first order: infinity) [-]
    double deficit = std::numeric_limits<double>::infinity();
};

class ShearClosure {
public:
    /// First order, from the coefficients A and D at the material's phi.
    static ShearClosure first_order(double A, double D);
    /// The full average, from a slice of the full-average table at the material's phi; A is the
    /// first-order A (the conductivity k = kappa a A d/(beta s) keeps it, as the issue states).
    static ShearClosure full(FullAverageTable::Slice slice, double A, double D);

    bool is_full() const { return full_.has_value(); }
    double A() const { return A_; }
    double D() const { return D_; }
    /// The ratio h must stay below: sin(phi) for the full average (the yield ellipse); the first
    /// order has none (infinity).
    double yield_ratio() const;

    /// Batch: the closure at ratios h[i], |h[i]| < yield_ratio(). out[i].m on entry is the
    /// starting guess of the inverse m(h) (full; 0 if none) and is replaced by the root.
    void at_ratio(std::span<const double> h, std::span<ShearPoint> out) const;
    /// step_tol: the inverse stops at a Newton step in m below step_tol m (a solver's initial
    /// guess needs far less than the default).
    ShearPoint at_ratio(double h, double m_guess = 0, double step_tol = 1e-13) const;
    /// The closure at m (h's sign is m's): one table lookup, with its slope (full).
    ShearPoint at_m(double m) const;

    /// Simple shear, B(m) = 0: production equals dissipation. first order m = (D/A)^(1/2)/2,
    /// ratio (A D)^(1/2); full by Brent on the slice (GSL), to 1e-14 relative in m.
    double simple_shear_m() const;
    double simple_shear_ratio() const { return at_m(simple_shear_m()).h; }

private:
    ShearClosure(double A, double D, std::optional<FullAverageTable::Slice> s);
    ShearPoint full_at_ratio(double h, double m_guess, double step_tol) const;
    ShearPoint full_point(double m, const FullAverageValues& v, double dH_dm) const;

    double A_ = 0, D_ = 0, sin_phi_ = 0;
    std::optional<FullAverageTable::Slice> full_;
};

}  // namespace granflow
