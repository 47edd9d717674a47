#pragma once
// The Gaussian strain-rate average (2.32) Savage 1998 of the plastic law, to first order in
// <e>/eps: A, A_normal, B, D and the full 3x3 response d<sigma_i>/d<e_k>, by three independent
// methods. Every estimate carries its value, an error estimate and its cost.
//
// With z = e/eps standard normal in (e_xx, e_yy, e_xy) and p = sigma/a + delta (PlasticLaw.hpp),
//   d<sigma_i>/d<e_k> = (a/eps) <p_i(z) z_k>        (derivative of the Gaussian weight in its mean)
//   A = <p_xy z_xy>/2,  A_normal = <(p_xx-p_yy)(z_xx-z_yy)>/4,  B = <(p_xx+p_yy)(z_xx+z_yy)>/4,
//   D = <p_xx z_xx + p_yy z_yy + 2 p_xy z_xy>        (2.39), xy and yx both counted (NOTES 5).
#include <cstddef>
#include <cstdint>
#include <array>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "granflow/base/Progress.hpp"
#include "granflow/model/Coefficients.hpp"

namespace granflow::tablegen {

enum class Method { Exact, Cubature, MonteCarlo, Sobol };
std::string to_string(Method m);
/// Parses "exact", "cubature", "montecarlo", "sobol"; a BadInput "method" names the allowed values.
Method parse_method(const std::string& s);

/// How the cubature covers strain-rate space (docs/performance.md compares them).
enum class CubatureScheme {
    R3,                ///< full 3-D integral over R^3, x = t/(1-t^2) per axis
    SphereShearAxis,   ///< radius analytic, 2-D over the unit sphere, polar axis e_xy (paper's (2.35))
    SphereBulkAxis,    ///< radius analytic, polar axis along e_xx = e_yy (the ellipse's long axis)
    SphereBulkGraded,  ///< as SphereBulkAxis, with cos(theta) graded by sinh toward the equator
};
std::string to_string(CubatureScheme s);
CubatureScheme parse_scheme(const std::string& s);

/// libcubature's two rules: h-adaptive (subdivision, Genz-Malik) or p-adaptive (nested
/// Clenshaw-Curtis of doubling degree).
enum class CubatureAlgorithm { H, P };
std::string to_string(CubatureAlgorithm a);
CubatureAlgorithm parse_algorithm(const std::string& s);

struct CubatureOptions {
    double rel_tol = 1e-12;                  ///< requested relative tolerance, [1e-12, 0.1]
    double abs_tol = 0;                      ///< requested absolute tolerance, [0, 1); 0: relative only
    std::size_t max_evaluations = 20000000;  ///< evaluation budget per phi
    CubatureScheme scheme = CubatureScheme::SphereBulkGraded;
    CubatureAlgorithm algorithm = CubatureAlgorithm::P;
};

struct MonteCarloOptions {
    std::size_t samples = 1000000;  ///< samples per phi (Sobol: in all shifts together)
    std::uint64_t seed = 1998;      ///< base seed; each phi draws its own stream from (seed, phi)
    std::size_t shifts = 16;        ///< Sobol only: random shifts that give the error estimate
};

struct CoefficientEstimate {
    double phi_deg = 0;
    Method method = Method::Exact;
    Coefficients value;
    /// Cubature and exact: absolute error estimate (a bound). Monte Carlo and Sobol: one standard error.
    Coefficients error;
    DerivedErrors derived_error;
    Jacobian jacobian{};        ///< d<sigma_i>/d<e_k>, row-major (xx, yy, xy) [a/eps]
    Jacobian jacobian_error{};  ///< same convention as `error`
    std::size_t evaluations = 0;  ///< integrand evaluations, samples, or Carlson calls
    bool converged = true;        ///< cubature: every component met rel_tol within the budget
};

struct EstimateOptions {
    CubatureOptions cubature;
    MonteCarloOptions montecarlo;
    unsigned threads = 1;  ///< worker threads over phi
    /// Called after each phi finishes, with (done, total), from one thread at a time.
    ProgressCallback progress;
};

/// Batch: one estimate per phi [deg] in [0.01, 90], in the order given. Runs in parallel over phi.
std::vector<CoefficientEstimate> estimate(std::span<const double> phi_deg, Method method,
                                          const EstimateOptions& options = {});

/// The mean stress <sigma>/a of (2.32) at a finite mean strain rate, by Monte Carlo.
struct StressAverage {
    double sxx = 0, syy = 0, sxy = 0;           ///< <sigma_ij>/a
    double sxx_err = 0, syy_err = 0, sxy_err = 0;  ///< one standard error each
    std::size_t samples = 0;
};

/// (2.32) in full, not only to first order: <sigma>/a at mean strain rates m (in units of eps),
/// one estimate per mean, all from the same samples (common random numbers).
std::vector<StressAverage> mean_stress_average(double phi_deg, std::span<const double> mean_xx,
                                               std::span<const double> mean_yy, std::span<const double> mean_xy,
                                               const MonteCarloOptions& o);

/// d<sigma>/a / d(delta) along a direction of the mean, (<sigma>(+delta dir) - <sigma>(-delta dir))/(2 delta),
/// from paired samples, so that its standard error is that of the difference. An independent
/// check of the first-order response (units a/eps), which the other methods get by
/// differentiating the Gaussian weight.
StressAverage mean_stress_slope(double phi_deg, const double direction[3], double delta, const MonteCarloOptions& o);

/// Checks tolerances, budgets and sample counts: a BadInput names the field (rel_tol, abs_tol,
/// algorithm, max_evaluations, samples, shifts), its value and the allowed range.
void validate(const CubatureOptions& o);
void validate(const MonteCarloOptions& o, Method m);

/// The per-phi random stream seed derived from (seed, phi): a table row is reproducible alone.
std::uint64_t stream_seed(std::uint64_t seed, double phi_deg);

}  // namespace granflow::tablegen
