#pragma once
// One-dimensional roots: Brent's method (GSL's brent solver) for the problems whose functions are
// costly (a chute solve, a cubature, a table slice), and bisection to the last bit for cheap
// monotone ones. The safeguarded Newton iterations of ν(a, T) (Model.cpp) and of the full
// average's inverse (ShearClosure.cpp, FullAverageTable.cpp) keep their own loops: each carries
// its own derivative and bracket update.
#include <functional>

namespace granflow::numerics {

struct BrentOptions {
    double epsrel = 1e-14;   ///< stop once gsl_root_test_interval(lower, upper, 0, epsrel) passes
    int max_iterations = 200;
};

/// Where Brent's method stopped: the root and the bracket around it, and the iterations made.
struct BrentRoot {
    double root = 0, lower = 0, upper = 0;
    int iterations = 0;
};

/// A root of f in [lo, hi] by Brent's method: f(lo) and f(hi) must be finite and not have the same
/// strict sign (an Error naming `what` otherwise, "<what> does not change sign on [lo, hi]"). Each
/// f is evaluated once per point, the two ends included. Stops when the bracket passes GSL's
/// interval test, when `stop(root)` (if given) says so after an iteration, after max_iterations,
/// or when f throws or returns a value that is not finite (the last root stands); what f threw is
/// rethrown. GSL's error handler is never reached, so none is switched.
BrentRoot brent(const std::function<double(double)>& f, double lo, double hi, const BrentOptions& o = {},
                const std::function<bool(double)>& stop = {}, const char* what = "the function");

/// The root of an increasing f in [lo, hi] by bisection (f(lo) < 0 < f(hi)) to the last bit:
/// halves until the midpoint is an end, at most 200 times.
template <class F>
double bisect(const F& f, double lo, double hi) {
    for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (f(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace granflow::numerics
