#pragma once
// The one progress report of granflow's long runs: tablegen's batches (parallel_for), the figures
// and the sweeps all call a ProgressCallback with a Progress. What a program draws from it (a bar,
// a "[k/n] step" line, nothing) is the program's: the libraries never write to the terminal.
#include <cstddef>
#include <functional>
#include <string>

namespace granflow {

struct Progress {
    std::size_t done = 0, total = 0;  ///< items (angles, cases, figure steps) finished, of all
    std::size_t failed = 0;           ///< of those done, how many failed (a sweep's cases)
    double elapsed_s = 0;             ///< since the run began [s]; 0 where the caller does not time it
    std::string what;                 ///< the step now under way, where there are named steps
};

/// Called from one thread at a time; a callback that throws stops the run that called it.
using ProgressCallback = std::function<void(const Progress&)>;

}  // namespace granflow
