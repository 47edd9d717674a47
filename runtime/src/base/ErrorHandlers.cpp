#include "granflow/base/ErrorHandlers.hpp"

#include <gsl/gsl_errno.h>

#include <mutex>

namespace granflow {

namespace {

// GSL's handler is one process-wide pointer: one count under one lock. The first scope saves
// the program's handler and sets GSL's "off" one, learning its address; the last puts the
// program's back, unless the program set another meanwhile (then that one stays). The lock is
// taken twice per scope (tens of ns), so scopes sit at the entry points that call GSL, not in
// per-point kernels.
std::mutex gsl_lock;
int gsl_depth = 0;
gsl_error_handler_t* gsl_saved = nullptr;
gsl_error_handler_t* gsl_off = nullptr;

}  // namespace

GslErrorsOff::GslErrorsOff() {
    const std::lock_guard<std::mutex> l(gsl_lock);
    if (gsl_depth++ == 0) {
        gsl_saved = gsl_set_error_handler_off();
        gsl_off = gsl_set_error_handler_off();  // returns the "off" handler just set
    }
}

GslErrorsOff::~GslErrorsOff() {
    const std::lock_guard<std::mutex> l(gsl_lock);
    if (--gsl_depth == 0) {
        gsl_error_handler_t* now = gsl_set_error_handler(gsl_saved);
        if (now != gsl_off) gsl_set_error_handler(now);  // the program set its own meanwhile
    }
}

}  // namespace granflow
