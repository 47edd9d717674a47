#pragma once
// Verifies a coefficient table: schema, cross-check verdicts, and a fresh regeneration of some
// of its rows by the settings stored in its provenance.
#include <cstddef>
#include <string>
#include <vector>

#include "granflow/Coefficients.hpp"

namespace granflow::tablegen {

struct RegeneratedRow {
    double phi_deg = 0;
    Coefficients stored, cubature, exact;
    /// max over A, A_normal, B, D of |regenerated - stored| / stored error estimate (<= 1 passes)
    double cubature_mismatch = 0;
    /// max over A, A_normal, B, D of |regenerated - stored| / stored standard error (same seed: ~0)
    double montecarlo_mismatch = 0;
};

/// A stored row at one of the summary angles.
struct SummaryRow {
    double phi_deg = 0;
    Coefficients value, error;
};

/// The angles the summary shows when the grid has them [deg].
inline constexpr double kSummaryAngles[] = {0.01, 0.1, 0.5, 1, 5, 10, 20, 25, 30, 45, 60, 90};

struct VerifyReport {
    std::string path, generator_version, created_utc, scheme;
    std::size_t n_phi = 0, mc_samples = 0;
    double phi_min = 0, phi_max = 0, rel_tol = 0;
    std::size_t cubature_failures = 0;    ///< rows whose cubature disagrees with exact beyond its estimate
    std::size_t montecarlo_outliers = 0;  ///< rows with a Monte Carlo deviation beyond 4 sigma
    double expected_outliers = 0;         ///< what chance alone gives for a correct table
    double max_rel_error_vs_exact = 0;    ///< cubature vs exact, over rows and A, A_normal, B, D
    double max_montecarlo_z = 0;
    std::vector<RegeneratedRow> regenerated;
    std::vector<SummaryRow> summary;  ///< stored rows at kSummaryAngles (first and last if none)
    bool ok() const;
};

/// Reads and checks `path`; regenerates `rows` rows spread over the grid. Errors name the dataset.
VerifyReport verify_table(const std::string& path, std::size_t rows, unsigned threads);

}  // namespace granflow::tablegen
