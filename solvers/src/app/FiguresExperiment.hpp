#pragma once
// Private to `granflow figures`: Figures 17-19, the chute as an experiment runs it (issue 15).
#include <functional>
#include <string>

#include "granflow/io/AtomicFile.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/app/Figures.hpp"

namespace granflow::solvers {

/// Figures 17 (flux against nu_w), 18 (nu_w and u_s against a given flux) and 19 (the layers
/// against b with the material's a0 beside the paper's mode), from Figure 9's solved problem and
/// the a0 it implies; each stages its CSV in `out` and its manifest entry in `run`. `step` is
/// called once per figure.
void experiment_figures(FiguresRun& run, OutputSet& out, const ChuteResult& fig9,
                        const std::function<void(const std::string&)>& step);

}  // namespace granflow::solvers
