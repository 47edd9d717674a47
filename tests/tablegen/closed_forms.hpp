#pragma once
// Independent truths for the coefficients, derived by hand in docs/carlson-reduction.md §4.
#include <gsl/gsl_integration.h>

#include <cmath>
#include <numbers>

#include "granflow/model/Coefficients.hpp"

namespace granflow::test {

/// phi = 90 deg (e = 1): Delta^2 = 2 + 2 u_3^2 on the sphere, elementary integrals.
inline Coefficients closed_form_90() {
    const double r = std::sqrt(std::numbers::pi), s = std::sqrt(2.0), h = std::asinh(1.0);
    const double B = (1.5 * h - 0.5 * s) / r;
    return {(s - h) / r, B, B, 2.0 * (s + h) / r};
}

/// phi = 45 deg (e^2 = 2): lam_1 = lam_3 gives A = B/2 and B = 1/sqrt(2 pi).
inline double closed_form_45_B() { return 1.0 / std::sqrt(2.0 * std::numbers::pi); }

/// phi -> 0: A / sin^2(phi) = (ln(1/sin phi) + ln 4 + C) / sqrt(pi) + O(sin^2 phi ln sin phi), with
/// C = (1/2) int_0^inf [f(t) - H(1 - t)] dt / t, f(t) = (1 + 4t)^(-1/2) (1 + 8t)^(-3/2),
/// evaluated here by GSL's adaptive quadrature (a method independent of the code under test).
inline double small_phi_constant() {
    gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
    auto f = [](double t) { return std::pow(1 + 4 * t, -0.5) * std::pow(1 + 8 * t, -1.5); };
    gsl_function lo{[](double t, void* p) {
                        auto& g = *static_cast<decltype(f)*>(p);
                        return (g(t) - 1.0) / t;
                    },
                    &f};
    gsl_function hi{[](double t, void* p) { return (*static_cast<decltype(f)*>(p))(t) / t; }, &f};
    double a, b, ea, eb;
    gsl_integration_qags(&lo, 0, 1, 0, 1e-13, 1000, w, &a, &ea);
    gsl_integration_qagiu(&hi, 1, 0, 1e-13, 1000, w, &b, &eb);
    gsl_integration_workspace_free(w);
    return 0.5 * (a + b);
}

inline double small_phi_A_over_s2(double sin_phi) {
    return (std::log(1.0 / sin_phi) + std::log(4.0) + small_phi_constant()) / std::sqrt(std::numbers::pi);
}

}  // namespace granflow::test
