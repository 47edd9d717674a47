#pragma once
// GSL's process-wide error handler (issue 25 §5: no library call changes process-wide state).
//
// GSL calls its error handler before a failing function returns; the default handler aborts.
// The runtime library (granflow::runtime) never touches the handler: it calls only GSL routines
// whose inputs it has checked so that they cannot fail (R_D on [6e-8, 4]; Brent on a bracket that
// straddles its root with finite values), and the test
// ErrorHandlers.TheRuntimeNeverCallsGslsErrorHandler holds it to that. docs/cpp.md says what
// remains for a host (an allocation failure inside GSL still reaches the handler).
//
// GslErrorsOff is what is left of the old way, for code outside the runtime that has not been
// moved to checked inputs yet (the chute's ODE sampling and root bracketing in the solvers,
// tablegen's averaging): it turns the handler off for the scope's life, counted across threads
// and nesting, and puts the program's back after. While such a scope runs, GSL errors raised by
// a host's own code in another thread return their codes instead of reaching its handler, and
// setting the handler is an unsynchronised write of GSL's global. Do not use it in new code.
//
// HDF5's automatic error printing is handled per call, inside Hdf5File (io/Hdf5File.cpp).
namespace granflow {

/// GSL's error handler off for the scope's life (counted across threads and nesting).
class GslErrorsOff {
public:
    GslErrorsOff();
    ~GslErrorsOff();
    GslErrorsOff(const GslErrorsOff&) = delete;
    GslErrorsOff& operator=(const GslErrorsOff&) = delete;
};

}  // namespace granflow
