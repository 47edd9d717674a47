#pragma once
// `granflow chute`: a scene's vertical-chute problem, solved to the scene's tolerance with a
// refinement-based error estimate, its boundary layers measured and its profiles sampled. The
// result is returned; Writers.hpp turns it into files (docs/chute.md).
#include <string>
#include <vector>

#include "granflow/solvers/ChuteSolver.hpp"
#include "granflow/solvers/Scene.hpp"

namespace granflow::solvers {

/// The scene's chute problem, validated; reads only A and D from the table. A BadInput names
/// the key and where it was set (the scene file or the --set).
ChuteProblem chute_problem(const Scene& s);

/// Everything a chute run computed.
struct ChuteResult {
    ChuteProblem problem;
    ChuteRun run;                     ///< the extrapolated solution, its error estimate and layers
    double rel_tol = 0;               ///< the tolerance it was solved to
    std::vector<ChuteSample> samples; ///< at the distances asked for
    /// <e_xy>/eps at the wall, where the first-order expansion (2.36) is pushed furthest
    /// (NOTES 8); by (4.7)-(4.9) it equals tan(delta)/(2A).
    double exy_over_eps_wall = 0;
};

/// Solves the scene's chute at chute.rel_tol from `points`, and samples it at eta/d. Nothing is
/// written.
ChuteResult run_chute(const Scene& s, const std::vector<double>& sample_eta_d = {}, int points = 101,
                      int max_points = 200001);

}  // namespace granflow::solvers
