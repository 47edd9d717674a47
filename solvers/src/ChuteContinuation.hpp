#pragma once
// Private to the chute solver: where a solve starts when no start is given. Wide channels are
// reached by continuation in the half-width, fine meshes from a 201-point solve.
#include "granflow/solvers/ChuteSolver.hpp"

namespace granflow::solvers::chute {

/// An initial guess at half-width b [m] from a solution at a smaller half-width: a and S scale
/// with b, S keeps its shape in y/b, T its shape in the distance from the wall, scaled as T_w ~ a.
ChuteSolution widen(const ChuteSolution& x, double b);

/// Continuation in the half-width from b = 16d (solved directly) to p's, on `points` nodes, with
/// step control; a NoConvergence naming where the solution branch ends if it ends before p's b.
ChuteSolution continue_in_width(const ChuteProblem& p, int points);

/// The start solve_chute makes when it is given none: continuation in b beyond 64d, a 201-point
/// solve for more than 401 points, or nothing (an empty solution: the crude start will do).
ChuteSolution coarse_start(const ChuteProblem& p, int points);

}  // namespace granflow::solvers::chute
