#pragma once
// Writes the coefficient table (schema: granflow/tables/TableSchema.hpp, docs/table-format.md)
// atomically: a temporary file, then a rename. A failed or interrupted run leaves no table behind.
#include <cstdint>
#include <string>
#include <vector>

#include "granflow/tables/TableSchema.hpp"
#include "granflow/averaging/GaussianAverage.hpp"

namespace granflow::tablegen {

/// Monte Carlo must agree with exact within this many standard errors.
inline constexpr double kMonteCarloSigmas = 4.0;

/// One phi of the table: the three independent methods.
struct TableRow {
    CoefficientEstimate cubature, montecarlo, exact;
};

/// The per-row verdicts of the cross-check.
struct CrossCheck {
    /// max over A, A_normal, B, D of |cubature - exact| / (cubature error + exact error); <= 1 passes.
    double cubature_excess = 0;
    /// max over A, A_normal, B, D of |montecarlo - exact| / standard error; <= 4 passes.
    double montecarlo_z = 0;
    bool cubature_ok() const { return cubature_excess <= 1.0; }
    bool montecarlo_ok() const { return montecarlo_z <= kMonteCarloSigmas; }
};
CrossCheck cross_check(const TableRow& row);
/// The same verdicts from the numbers alone (as stored in a table).
CrossCheck cross_check(const Coefficients& cubature, const Coefficients& cubature_error, bool converged,
                       const Coefficients& montecarlo, const Coefficients& montecarlo_stderr,
                       const Coefficients& exact, const Coefficients& exact_error);

/// How the table was made: stored as provenance attributes.
struct TableSettings {
    std::string grid = schema::kGridKindList;  ///< schema::kGridKindUniform, kGridKindPerOctave or kGridKindList
    double grid_step = 0;       ///< uniform grids [deg]
    std::int64_t grid_per_octave = 0;
    CubatureOptions cubature;
    MonteCarloOptions montecarlo;
    unsigned threads = 1;
    double elapsed_seconds = 0;
};

/// Writes the table to `path` atomically (temporary file, then rename).
void write_table(const std::string& path, const std::vector<TableRow>& rows, const TableSettings& settings);
/// Writes the table into an open-for-writing file path as is (the caller owns atomicity).
void write_table_file(const std::string& path, const std::vector<TableRow>& rows, const TableSettings& settings);

}  // namespace granflow::tablegen
