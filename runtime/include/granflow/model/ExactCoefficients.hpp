#pragma once
// Exact A, A_normal, B, D by reduction of the Gaussian average (2.32) to Carlson's symmetric
// elliptic integrals R_D (GSL). Derivation: docs/carlson-reduction.md.
#include <cstddef>
#include <span>

#include "granflow/model/Coefficients.hpp"

namespace granflow {

struct ExactEstimate {
    Coefficients value;
    Coefficients error;            ///< absolute error bound propagated from GSL's R_D estimates
    std::size_t evaluations = 0;   ///< Carlson R_D calls
};

/// Batch: exact coefficients at each phi [deg] in [0.01, 90]. out.size() == phi_deg.size().
void exact_coefficients(std::span<const double> phi_deg, std::span<ExactEstimate> out);

/// The batch of one.
ExactEstimate exact_coefficients(double phi_deg);

}  // namespace granflow
