#pragma once
// Private to the chute solver: the mesh across the half-width, graded toward the wall.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "granflow/model/Model.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

namespace granflow::solvers::chute {

/// Nodes y_0 = 0 (centre) < ... < y_N = b (wall) [m] and the intervals h_i = y_{i+1} - y_i.
struct Grid {
    std::vector<double> y, h;
    /// The map's derivative in the node index, dy/di at the nodes [m]: quadrature in i, where the
    /// integrands are smooth, rather than in y (ChuteEquations::solution).
    std::vector<double> dy;
    double alpha = 0;  ///< the grading of eta = b sinh(alpha (1 - t))/sinh(alpha); 0: uniform
    double c = 0;      ///< the full average's log map, xi(eta) = eta + c L ln(1 + eta/L); 0: not used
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

/// The log map's K: its spacing is K (L + eta)/N out to eta ~ c L (about 25 L/N at the wall, the
/// sinh map's), then uniform. Measured on the paper's full-average chute at b = 10d: K = 20, 25,
/// 30 and 35 give estimates 5.9, 5.1, 4.8 and 5.0e-8 at 101 points (docs/full-average.md).
inline constexpr double kLogWall = 25;

/// The log map's weight c for a half-width b and wall scale L [m]: spacing K (L + eta)/N near the
/// wall, c = b/(L (K - ln(1 + b/L))) (K = kLogWall); 0 (uniform) when b <= K L.
double log_grading(double b, double L);

/// The log map on N + 1 = points nodes: xi(eta) = eta + c L ln(1 + eta/L) at xi = (1 - i/N) xi(b),
/// eta = b - y the distance from the wall. The node density 1 + c L/(L + eta) is 1 + c at the
/// wall and falls to 1 (uniform) beyond eta ~ c L, unlike the sinh map, whose spacing keeps
/// growing as alpha eta/N to the centre and so starves the core when the wall scale is small.
/// With it the full average's wall layer (m ~ (gap + eta)^(-1/2)) has a fixed number of nodes per
/// octave of gap + eta.
Grid log_graded_grid(double b, int points, double L, double c);

/// The first node of the k-node stencil around node (or interval) i of an n-node mesh: two
/// nodes before it, kept inside 0 .. n - 1 (k <= n).
inline std::size_t stencil_start(std::size_t i, std::size_t n, std::size_t k) {
    return std::min(i >= 2 ? i - 2 : 0, n - k);
}

/// The Lagrange polynomial through f at the six nodes j0 .. j0 + 5, at the node index j0 + t
/// (t in [0, 5] inside the stencil).
double lagrange6(const std::vector<double>& f, std::size_t j0, double t);

/// f at the node index i + 1/2 (0 <= i < n - 1, n = f.size()) by the Lagrange interpolant through
/// the six nodes around it (kept inside 0 .. n - 1), error O(h^6) on a smooth map; linear below
/// six nodes. Nested meshes put every new node there.
double at_midpoint(const std::vector<double>& f, std::size_t i);

/// f, given on a mesh, at node i of the mesh that halves its every interval: f[i/2] at even i,
/// at_midpoint(f, i/2) at odd i.
inline double on_refined(const std::vector<double>& f, std::size_t i) {
    return i % 2 == 0 ? f[i / 2] : at_midpoint(f, i / 2);
}

/// d/dy at y[i] of the polynomial through f at the nodes j0 .. j0 + m - 1 (Lagrange form).
double node_slope(const std::vector<double>& y, const std::vector<double>& f, std::size_t i, std::size_t j0,
                  std::size_t m);

/// The chute's mesh: wall spacing about L/4 at 100 points, halving with the point count, where L
/// is the smallest of d, the decay length and the wall length: the sinh map at first order, the
/// log map for the full average (its wall length is 1e-3 d in the paper's case). Neither map
/// depends on the point count, so the mesh on 2N + 1 points halves every interval of the one on N + 1.
Grid chute_grid(const ChuteProblem& p, const Model& m, int points);

}  // namespace granflow::solvers::chute
