#pragma once
// granflow and the process-wide error state of GSL and HDF5 (issue 14: no surprises in a host
// program).
//
// GSL calls its error handler before a failing function returns; the default handler aborts.
// HDF5 prints a stack of messages to stderr for every failed call. granflow checks every return
// code itself and reports failures as its own Errors, so while it works it wants GSL's handler
// off and HDF5's printing quiet. It does that for as long as it is working and no longer:
//   - GSL's handler is one process-wide pointer. The first granflow call that needs it (in any
//     thread) saves the program's handler and turns it off; when the last returns, the program's
//     is back (or the one the program set meanwhile, if it did).
//   - HDF5's printing is per thread (Debian's HDF5 is thread-safe): each thread's first open
//     file saves that thread's function and turns printing off; its last closed file puts it
//     back. An Hdf5File is opened, used and closed in one thread.
//
// Caveats for threaded hosts: while a granflow call runs in one thread, GSL errors raised by the
// host's own code in another thread return their codes instead of reaching its handler; and
// setting GSL's handler is an unsynchronised write of that global, as it is in any GSL program.
namespace granflow {

/// GSL's error handler off for the scope's life (counted across threads and nesting).
class GslErrorsOff {
public:
    GslErrorsOff();
    ~GslErrorsOff();
    GslErrorsOff(const GslErrorsOff&) = delete;
    GslErrorsOff& operator=(const GslErrorsOff&) = delete;
};

/// HDF5's automatic error printing (H5E_DEFAULT) off for the scope's life in this thread
/// (counted per thread).
class Hdf5ErrorsQuiet {
public:
    Hdf5ErrorsQuiet();
    ~Hdf5ErrorsQuiet();
    Hdf5ErrorsQuiet(const Hdf5ErrorsQuiet&) = delete;
    Hdf5ErrorsQuiet& operator=(const Hdf5ErrorsQuiet&) = delete;
};

}  // namespace granflow
