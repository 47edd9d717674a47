#pragma once
// Private to the chute solver: the mesh across the half-width, graded toward the wall.
#include <vector>

#include "granflow/Model.hpp"
#include "granflow/solvers/ChuteSolver.hpp"

namespace granflow::solvers::chute {

/// Nodes y_0 = 0 (centre) < ... < y_N = b (wall) [m] and the intervals h_i = y_{i+1} - y_i.
struct Grid {
    std::vector<double> y, h;
    double alpha = 0;  ///< the grading of eta = b sinh(alpha (1 - t))/sinh(alpha); 0: uniform
};

/// The length over which T decays in the core, l = d (2 kappa A/(beta^2 D))^(1/2) at nu_c [m]
/// (2.6 d in the paper's case, 0.004 d at phi = 0.01 deg).
double decay_length(const ChuteProblem& p, const Model& m);

/// The full average's wall scale [m] (infinite at first order): the smaller of the distance over
/// which the yield deficit sin(phi) - S/a doubles from its wall value, b (sin(phi) - tan(delta))/tan(delta),
/// where m = <e_xy>/eps changes by its own size, and the wall layer's heating length
/// d (2 kappa A/(beta^2 |B_w|))^(1/2) at the wall's net dissipation B_w.
double wall_length(const ChuteProblem& p, const Model& m);

/// The grading alpha > 0 with alpha/sinh(alpha) = r, for 0 < r < 1 (bisection on [1e-6, 50]).
double grading(double r);

/// The sinh map on N + 1 = points nodes: eta = b - y = b sinh(alpha (1 - t))/sinh(alpha) at t = i/N
/// (alpha = 0: uniform).
Grid graded_grid(double b, int points, double alpha);

/// The chute's mesh: wall spacing about L/4 at 100 points, halving with the point count, where L
/// is the smallest of d, the decay length and the wall length. alpha does not depend on the point count, so the
/// mesh on 2N + 1 points halves every interval of the one on N + 1.
Grid chute_grid(const ChuteProblem& p, const Model& m, int points);

}  // namespace granflow::solvers::chute
