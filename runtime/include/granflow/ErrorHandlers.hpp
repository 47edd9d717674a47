#pragma once
// granflow and the process-wide error state of GSL and HDF5 (issue 14: no surprises in a host
// program).
//
// GSL calls its error handler before a failing function returns; the default handler aborts.
// HDF5 prints a stack of messages to stderr for every failed call. granflow checks every return
// code itself and reports failures as its own Errors, so while it works it wants GSL's handler
// off and HDF5's printing quiet. It does that for as long as it is working and no longer: the
// first granflow call that needs it (in any thread) saves the program's handler and turns it
// off; when the last such call returns, the program's handler is back. A host program that
// installs its own GSL handler or HDF5 error function keeps it.
//
// One consequence for threaded hosts: while a granflow call is running in one thread, GSL errors
// raised by the host's own code in another thread return their codes instead of reaching the
// host's handler (GSL's handler is one global).
namespace granflow {

/// GSL's error handler off for the scope's life (counted across threads and nesting).
class GslErrorsOff {
public:
    GslErrorsOff();
    ~GslErrorsOff();
    GslErrorsOff(const GslErrorsOff&) = delete;
    GslErrorsOff& operator=(const GslErrorsOff&) = delete;
};

/// HDF5's automatic error printing (H5E_DEFAULT) off for the scope's life (counted likewise).
class Hdf5ErrorsQuiet {
public:
    Hdf5ErrorsQuiet();
    ~Hdf5ErrorsQuiet();
    Hdf5ErrorsQuiet(const Hdf5ErrorsQuiet&) = delete;
    Hdf5ErrorsQuiet& operator=(const Hdf5ErrorsQuiet&) = delete;
};

}  // namespace granflow
