#pragma once
// `granflow chute`: a scene's vertical-chute problem, solved with a refinement-based error
// estimate, its boundary layers measured, and its outputs (docs/chute.md).
#include <string>
#include <vector>

#include "granflow/solvers/ChuteSolver.hpp"
#include "granflow/solvers/Scene.hpp"

namespace granflow::solvers {

/// The scene's chute: checks the cross-key ranges (delta <= arctan(sin phi),
/// nu0 < nu_wall < nu_center < nu_inf) and reads only A and D from the table.
ChuteProblem chute_problem(const Scene& s);

/// Boundary-layer thicknesses from the wall [m]: where u - u_s reaches 99% of its centre value,
/// where nu - nu_w reaches 99% of nu_c - nu_w, and where T falls to 1% of T_w.
struct BoundaryLayers {
    double u = 0, nu = 0, T = 0;
};
BoundaryLayers boundary_layers(const ChuteSolution& s);

/// Linear interpolation of the solution at distances eta from the wall [m].
struct ChuteSample {
    double eta, u_minus_us, T, nu;
};
std::vector<ChuteSample> sample(const ChuteSolution& s, const std::vector<double>& eta);

struct ChuteRun {
    ChuteSolution solution;     ///< Richardson-extrapolated from `points` and 2 points - 1 nodes
    double error_estimate = 0;  ///< relative, of the extrapolated scalars: from a third, coarser solve
    double error_bound = 0;     ///< relative: |extrapolated - fine|, the fine solve's own error (conservative)
    BoundaryLayers layers;
    std::vector<std::string> files;
};

/// Solves on ceil(points/2), `points` and 2 points - 1 nodes (each starting from the one before),
/// extrapolates the last two (Richardson, fourth order), estimates the extrapolated error from
/// the first two and measures the boundary layers.
ChuteRun solve_chute_extrapolated(const ChuteProblem& p, int points);

/// Refines from `start_points` (P, then 2P - 1, ...) until the error estimate of
/// solve_chute_extrapolated is at most rel_tol; an Error, naming the estimate reached, if that
/// would need more than max_points.
ChuteRun solve_chute_to_tolerance(const ChuteProblem& p, double rel_tol, int start_points = 101,
                                  int max_points = 200001);

/// solve_chute_to_tolerance at the scene's chute.rel_tol from `points`; then writes
/// summary.json, profile.csv and result.h5 into dir (atomically, after everything is verified).
ChuteRun run_chute(const Scene& s, const std::string& dir, const std::vector<double>& sample_eta_d, int points = 101,
                   int max_points = 200001);

}  // namespace granflow::solvers
