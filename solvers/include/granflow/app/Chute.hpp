#pragma once
// `granflow chute`: a scene's vertical-chute problem, solved to the scene's tolerance with a
// refinement-based error estimate, its boundary layers measured and its profiles sampled. The
// result is returned; Writers.hpp turns it into files (docs/chute.md).
#include <string>
#include <vector>

#include "granflow/problems/chute/ChuteSolver.hpp"
#include "granflow/app/Scene.hpp"

namespace granflow::solvers {

/// The scene's chute problem, validated; reads only A and D from the table. A BadInput names
/// the key and where it was set (the scene file or the --set). A key the scene's closure,
/// control or slip law does not use (material.a0 with chute.closure = "nu_center", say) is a
/// BadInput, never silently ignored; so is a parameter the slip law needs and the scene lacks.
ChuteProblem chute_problem(const Scene& s);

/// The scene's name of a slip law: "none", "given", "navier", "johnson-jackson".
const char* slip_law_name(WallSlip::Law law);

/// Everything a chute run computed.
struct ChuteResult {
    ChuteProblem problem;
    ChuteRun run;                     ///< the extrapolated solution, its error estimate and layers
    double rel_tol = 0;               ///< the tolerance it was solved to
    std::vector<ChuteSample> samples; ///< at the distances asked for
    /// <e_xy>/eps at the wall, where the first-order expansion (2.36) is pushed furthest
    /// (NOTES 8); by (4.7)-(4.9) it equals tan(delta)/(2A) at first order (with a Johnson-Jackson
    /// wall, (S_w/a)/(2A)).
    double exy_over_eps_wall = 0;
    /// chute.control = "mass_flux": the flux asked for [kg/(m s)] and the solves the root-find for
    /// nu_w made (problem.chute.nu_wall is then the nu_w found). 0 with chute.control = "nu_wall".
    double target_mass_flux = 0;
    int flux_solves = 0;
};

/// Solves the scene's chute at chute.rel_tol from `points`, and samples it at eta/d. Nothing is
/// written.
ChuteResult run_chute(const Scene& s, const std::vector<double>& sample_eta_d = {}, int points = 101,
                      int max_points = 200001);

}  // namespace granflow::solvers
