#pragma once
// Private to the chute solver: where a solve starts when no start is given. Wide channels are
// reached by continuation in the half-width, fine meshes from a 201-point solve.
#include <string>

#include "granflow/problems/chute/ChuteSolver.hpp"

namespace granflow::solvers::chute {

/// An initial guess at half-width b [m] from a solution at a smaller half-width: a and S scale
/// with b, S keeps its shape in y/b, T its shape in the distance from the wall, scaled as T_w ~ a.
ChuteSolution widen(const ChuteSolution& x, double b);

/// Continuation in the half-width from b = b_start d (solved directly) to p's, on `points` nodes,
/// with step control; a NoConvergence naming where the solution branch ends if it ends before p's b.
ChuteSolution continue_in_width(const ChuteProblem& p, int points, double b_start = 16);

/// Where the full average's continuation starts [d]: the widest of 2, 1, 0.5, 0.25 below
/// `below_d` at which Newton converges from the crude start (the wall layer is then a small part
/// of the heat balance); 0 if none does.
double full_start_width(const ChuteProblem& p, int points, double below_d);
inline constexpr double kFullStartWidth = 2;

/// solve_chute without the Johnson-Jackson wall's yield check (check_wall_yield): for the
/// intermediate solves of a continuation and of the refinement, whose wall may lie beyond yield
/// on the way. The drivers check the result they return.
ChuteSolution solve_chute_step(const ChuteProblem& p, int points, const ChuteSolution* start = nullptr);

/// With a Johnson-Jackson wall: a NoConvergence naming chute.specularity where the wall's shear
/// ratio S_w/a = tan(delta) + tau_c/a exceeds sin(phi). Nothing for the other slip laws.
void check_wall_yield(const ChuteProblem& p, const ChuteSolution& x, int points);

/// The start solve_chute makes when it is given none: continuation in b beyond 64d, a 201-point
/// solve for more than 401 points, or nothing (an empty solution: the crude start will do).
ChuteSolution coarse_start(const ChuteProblem& p, int points);

}  // namespace granflow::solvers::chute

namespace granflow::solvers {

/// For messages: what tan(delta) is compared with, "(AD)^1/2 = ..." at first order, the full
/// closure's simple-shear ratio otherwise.
std::string heating_threshold(const ChuteProblem& p);

}  // namespace granflow::solvers
