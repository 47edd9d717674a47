#include "granflow/numerics/Roots.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <exception>
#include <memory>

#include "granflow/base/Error.hpp"

namespace granflow::numerics {

namespace {

// What GSL's callback sees: f, its values at the two ends (GSL asks for them first, and they were
// already taken to check the bracket), and what f threw or whether it returned a value that is not
// finite. GSL never sees such a value, so it never calls its error handler (process-wide state, a
// host's to set: docs/cpp.md): the callback hands it a finite stand-in, and the iteration stops
// at once without reading what GSL made of it.
struct Callback {
    const std::function<double(double)>* f;
    double lo, hi, f_lo, f_hi;
    int ends_left = 2;
    std::exception_ptr error;
    bool not_finite = false;
};

double call(double x, void* data) {
    auto& c = *static_cast<Callback*>(data);
    if (c.ends_left > 0) {
        --c.ends_left;
        if (x == c.lo) return c.f_lo;
        if (x == c.hi) return c.f_hi;
    }
    try {
        const double v = (*c.f)(x);
        if (std::isfinite(v)) return v;
        c.not_finite = true;
    } catch (...) {
        c.error = std::current_exception();
    }
    return c.f_hi;  // finite, and ignored: the loop stops
}

}  // namespace

BrentRoot brent(const std::function<double(double)>& f, double lo, double hi, const BrentOptions& o,
                const std::function<bool(double)>& stop, const char* what) {
    Callback c{&f, lo, hi, f(lo), f(hi), 2, nullptr, false};
    if (!std::isfinite(c.f_lo) || !std::isfinite(c.f_hi))
        throw make_error(what, " is not finite at an end of [", lo, ", ", hi, "]");
    if ((c.f_lo < 0 && c.f_hi < 0) || (c.f_lo > 0 && c.f_hi > 0))
        throw make_error(what, " does not change sign on [", lo, ", ", hi, "]");
    std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> s(gsl_root_fsolver_alloc(gsl_root_fsolver_brent),
                                                                           &gsl_root_fsolver_free);
    if (!s) throw make_error("brent: cannot allocate the GSL root solver");
    gsl_function fn{call, &c};
    gsl_root_fsolver_set(s.get(), &fn, lo, hi);  // cannot fail: the ends are finite and straddle 0
    BrentRoot r{0.5 * (lo + hi), lo, hi, 0};
    while (r.iterations < o.max_iterations) {
        const int status = gsl_root_fsolver_iterate(s.get());
        ++r.iterations;
        if (c.error || c.not_finite || status != GSL_SUCCESS) break;
        r.root = gsl_root_fsolver_root(s.get());
        r.lower = gsl_root_fsolver_x_lower(s.get()), r.upper = gsl_root_fsolver_x_upper(s.get());
        if (stop && stop(r.root)) break;
        if (gsl_root_test_interval(r.lower, r.upper, 0, o.epsrel) != GSL_CONTINUE) break;
    }
    if (c.error) std::rethrow_exception(c.error);
    return r;
}

}  // namespace granflow::numerics
