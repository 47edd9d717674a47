#include "granflow/ErrorHandlers.hpp"

#include <gsl/gsl_errno.h>
#include <hdf5.h>

#include <mutex>

namespace granflow {

namespace {

// One count per kind, under one lock: the first scope saves the program's state and sets
// granflow's, the last puts the program's back. The lock is taken twice per scope (tens of ns),
// so scopes sit at the entry points that call GSL or HDF5, not in per-point kernels.
std::mutex gsl_lock, hdf5_lock;
int gsl_depth = 0, hdf5_depth = 0;
gsl_error_handler_t* gsl_saved = nullptr;
H5E_auto2_t hdf5_saved_func = nullptr;
void* hdf5_saved_data = nullptr;

}  // namespace

GslErrorsOff::GslErrorsOff() {
    const std::lock_guard<std::mutex> l(gsl_lock);
    if (gsl_depth++ == 0) gsl_saved = gsl_set_error_handler_off();
}

GslErrorsOff::~GslErrorsOff() {
    const std::lock_guard<std::mutex> l(gsl_lock);
    if (--gsl_depth == 0) gsl_set_error_handler(gsl_saved);
}

Hdf5ErrorsQuiet::Hdf5ErrorsQuiet() {
    const std::lock_guard<std::mutex> l(hdf5_lock);
    if (hdf5_depth++ == 0) {
        H5Eget_auto2(H5E_DEFAULT, &hdf5_saved_func, &hdf5_saved_data);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
}

Hdf5ErrorsQuiet::~Hdf5ErrorsQuiet() {
    const std::lock_guard<std::mutex> l(hdf5_lock);
    if (--hdf5_depth == 0) H5Eset_auto2(H5E_DEFAULT, hdf5_saved_func, hdf5_saved_data);
}

}  // namespace granflow
