#pragma once
// Refinement to a tolerance by Richardson extrapolation, for any discretised problem solved on
// nested meshes (ceil(P/2), P, 2P - 1, ...: each halves every interval of the one before) whose
// error expands in even powers of h. The problem supplies its solves, its extrapolation and its
// error estimate (Refinable below); this is the loop: the fourth-order estimate of three meshes,
// checked against the observed order with a fourth, coarser mesh once; Romberg's sixth-order
// column where the expansion shows; and refinement until the tolerance or the limit is reached.
#include <algorithm>
#include <optional>
#include <utility>

#include "granflow/base/Error.hpp"

namespace granflow::numerics {

/// The estimate of three meshes scaled by how fast the estimates of two triples fall: for an h^4
/// error the estimate falls 16x from one triple to the next, and a smaller fall r means a lower
/// order, whose error is the difference of the two extrapolations over r - 1, 15/(r - 1) times
/// the h^4 estimate (5x where the error is second order). Never lowered; left alone near the
/// rounding floor (below 1e-12), where the fall means nothing.
inline double with_observed_order(double estimate, double lower_estimate) {
    if (!(estimate > 1e-12)) return estimate;
    const double fall = std::max(lower_estimate / estimate, 1.5);
    return fall < 16 ? estimate * 15 / (fall - 1) : estimate;
}

/// Where refinement stopped short of the tolerance, for Refinable::limit: the best estimate and
/// its order, the middle mesh's points, the next refinement's, and the iterations spent.
struct RefinementState {
    double best;
    int best_order;
    int points, next, iterations;
};

/// What refine_to_tolerance asks of a problem (a concept in prose; see ChuteRefinement.cpp): the
/// types Solution and Run (with a double error_estimate), and
///   Solution solve(int points, const Solution* start)    throws NoConvergence
///   Solution predict(const Solution& coarser, const Solution& x)   a start on 2P - 1 points
///   Run combine(lo, coarse, fine)          Richardson, its error_estimate set
///   std::optional<Run> romberg(lower, lo, coarse, fine, const Run& upper, double raw, double lower_estimate)
///   Run accept(Run r, int iterations)      the accepted run, finished
///   int points(const Solution&), int iterations(const Solution&)
///   [[noreturn]] void limit(const RefinementState&)
template <class P>
typename P::Run refine_to_tolerance(P& p, double rel_tol, int start_points, int max_points) {
    using Solution = typename P::Solution;
    // Each refinement doubles the intervals; the new triple (P, 2P - 1, 4P - 3) reuses two solves.
    // Where the fourth-order estimate misses the tolerance, Romberg's next column is tried first:
    // it needs one more solve, on the coarsest mesh (ceil(P/4) points, a sixteenth of the next
    // refinement's), or none once a refinement has been made.
    Solution lo = p.solve((start_points + 1) / 2, nullptr);
    Solution coarse = p.solve(start_points, &lo);
    const Solution first = p.predict(lo, coarse);
    Solution fine = p.solve(2 * start_points - 1, &first);
    std::optional<Solution> lower;
    double lower_estimate = 0;  // the fourth-order estimate of (lower, lo, coarse)
    int iterations = p.iterations(lo) + p.iterations(coarse) + p.iterations(fine);
    for (bool tried = false;;) {  // tried: the coarsest solve, below lo
        auto r = p.combine(lo, coarse, fine);
        const double raw = r.error_estimate;
        if (lower) r.error_estimate = with_observed_order(raw, lower_estimate);
        if (r.error_estimate <= rel_tol) return p.accept(std::move(r), iterations);
        const int below = (p.points(lo) + 1) / 2;
        if (!tried && below >= 9) {  // the coarsest solve, once: a failure there only rules the column out
            tried = true;
            try {
                lower = p.solve(below, &lo);
                iterations += p.iterations(*lower);
                lower_estimate = p.combine(*lower, lo, coarse).error_estimate;
                r.error_estimate = with_observed_order(raw, lower_estimate);
            } catch (const NoConvergence&) {
                lower.reset();
            }
        }
        double best = r.error_estimate;
        int best_order = 4;
        if (lower) {
            // The column's guard compares the h^4 estimates themselves (raw, not order-checked).
            if (auto r6 = p.romberg(*lower, lo, coarse, fine, r, raw, lower_estimate)) {
                if (r6->error_estimate <= rel_tol) return p.accept(std::move(*r6), iterations);
                best = r6->error_estimate, best_order = 6;
            }
        }
        const int next = 2 * p.points(fine) - 1;
        if (next > max_points) p.limit({best, best_order, p.points(coarse), next, iterations});
        lower = std::move(lo), lower_estimate = raw;
        lo = std::move(coarse);
        coarse = std::move(fine);
        const Solution start = p.predict(lo, coarse);
        fine = p.solve(next, &start);
        iterations += p.iterations(fine);
    }
}

}  // namespace granflow::numerics
