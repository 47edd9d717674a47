#pragma once
// Private to the chute solver: its names for the generic bordered block Newton
// (granflow/numerics/BlockNewton.hpp), with which the chute's unknowns are s (first), m (second)
// and a (the border unknown).
#include "granflow/numerics/BlockNewton.hpp"

namespace granflow::solvers::chute {

using numerics::BlockWork;
using numerics::Blocks;
using numerics::damped_newton;
using numerics::NewtonOptions;
using numerics::NewtonResult;
using numerics::NewtonSystem;
using numerics::NewtonWork;
using numerics::solve_blocks;

}  // namespace granflow::solvers::chute
