#include "granflow/base/ErrorHandlers.hpp"

#include <gsl/gsl_errno.h>
#include <hdf5.h>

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

// HDF5 (Debian builds it thread-safe, H5_HAVE_THREADSAFE) keeps an error stack, and its
// automatic printing, per thread: a count and the saved function per thread, no lock (so a
// fork() while another thread is inside a scope cannot leave a lock taken in the child).
thread_local int hdf5_depth = 0;
thread_local H5E_auto2_t hdf5_saved_func = nullptr;
thread_local void* hdf5_saved_data = nullptr;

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

Hdf5ErrorsQuiet::Hdf5ErrorsQuiet() {
    if (hdf5_depth++ == 0) {
        H5Eget_auto2(H5E_DEFAULT, &hdf5_saved_func, &hdf5_saved_data);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
}

Hdf5ErrorsQuiet::~Hdf5ErrorsQuiet() {
    if (--hdf5_depth == 0) {
        H5E_auto2_t now = nullptr;
        void* now_data = nullptr;
        H5Eget_auto2(H5E_DEFAULT, &now, &now_data);
        if (now == nullptr) H5Eset_auto2(H5E_DEFAULT, hdf5_saved_func, hdf5_saved_data);  // else: the program's
    }
}

}  // namespace granflow
