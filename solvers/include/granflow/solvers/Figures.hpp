#pragma once
// `granflow figures`: the data of every figure of Savage (1998) that has data — 4 (A), 5 (zeta/mu),
// 6 (D) from the coefficient table with its exact and Monte Carlo cross-checks, 7 (the stress ratio
// of simple shear beside kinetic theory) and 9-12 (the chute profiles) from the paper's scenes —
// as CSV, with a manifest that scripts/plot-figures turns into the PNGs (docs/figures.md).
#include <functional>
#include <string>
#include <vector>

namespace granflow::solvers {

struct FigureData {
    int number = 0;         ///< the paper's figure number
    std::string name;       ///< file stem, e.g. "fig04-A", "fig09-chute-b10"
    std::string kind;       ///< "coefficient", "stress-ratio" or "chute": how it is plotted
    std::string title;      ///< what the figure shows
    std::string caption;    ///< the parameters behind it
    std::string csv, png;   ///< paths; png is written by the plotting step
    std::string quantity;   ///< coefficient figures: the CSV column plotted ("A", "zeta_over_mu", "D")
};

struct FiguresRun {
    std::vector<FigureData> figures;
    std::string manifest;   ///< DIR/figures.json: what scripts/plot-figures reads
};

/// Computes every figure's data into `dir` (created if missing): DIR/figNN-*.csv, each written
/// atomically, the full outputs of each scene run under DIR/runs/, and DIR/figures.json.
/// `table` is the coefficient table (every figure reads it); `scenes_dir` holds the
/// paper-fig*.toml scenes. `progress(done, total, what)` is called before each step.
FiguresRun make_figures(const std::string& dir, const std::string& table, const std::string& scenes_dir,
                        const std::function<void(int, int, const std::string&)>& progress = {});

}  // namespace granflow::solvers
