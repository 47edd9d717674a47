#include "granflow/model/Coefficients.hpp"

#include <cmath>

namespace granflow {

double Coefficients::stress_ratio() const { return std::sqrt(A * D); }

DerivedErrors propagate_bound(const Coefficients& v, const Coefficients& e) {
    const double rA = std::fabs(e.A / v.A), rB = std::fabs(e.B / v.B), rD = std::fabs(e.D / v.D);
    return {v.zeta_over_mu() * (rA + rB), v.stress_ratio() * 0.5 * (rA + rD)};
}

Jacobian jacobian_from(const Coefficients& c) {
    return {c.A_normal + c.B, c.B - c.A_normal, 0.0,  //
            c.B - c.A_normal, c.A_normal + c.B, 0.0,  //
            0.0, 0.0, 2.0 * c.A};
}

Jacobian jacobian_error_from(const Coefficients& e) {
    const double mix = e.A_normal + e.B;  // A_n + B and B - A_n alike
    return {mix, mix, 0.0, mix, mix, 0.0, 0.0, 0.0, 2.0 * e.A};
}

}  // namespace granflow
