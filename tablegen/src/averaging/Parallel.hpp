#pragma once
// tablegen's name for the one thread pool (runtime/include/granflow/base/Parallel.hpp).
#include "granflow/base/Parallel.hpp"

namespace granflow::tablegen::detail {
using granflow::parallel_for;
}  // namespace granflow::tablegen::detail
