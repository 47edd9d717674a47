#pragma once
// `granflow figures`: the data of every figure of Savage (1998) that has data — 4 (A), 5 (zeta/mu),
// 6 (D) from the coefficient table with its exact and Monte Carlo cross-checks, 7 (the stress ratio
// of simple shear beside kinetic theory) and 9-12 (the chute profiles) from the paper's scenes —
// and granflow's own 13-16, the full Gaussian average (2.32) against the paper's first order
// (issue 13, docs/full-average.md): 13 the simple-shear stress ratio against phi, 14 H_xy and
// E_Delta against <e_xy>/eps, 15 the chutes of 9-12 with both closures, 16 the admissible
// (b, delta) map — as CSV, with a manifest that scripts/plot-figures turns into the PNGs
// (docs/figures.md).
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/base/Progress.hpp"
#include "granflow/io/AtomicFile.hpp"

namespace granflow::solvers {

struct FigureData {
    int number = 0;         ///< the paper's figure number (13-16: granflow's own, beyond the paper's)
    std::string name;       ///< file stem, e.g. "fig04-A", "fig09-chute-b10"
    std::string kind;       ///< how it is plotted: "coefficient", "stress-ratio", "chute", "full-shear-ratio",
                            ///< "full-average", "chute-closures" or "delta-map"
    std::string title;      ///< what the figure shows
    std::string caption;    ///< the parameters behind it
    std::string csv, png;   ///< names in the output folder; png is written by the plotting step
    std::string quantity;   ///< coefficient figures: the CSV column plotted ("A", "zeta_over_mu", "D")
    /// More manifest keys of this figure (a JSON object): "full-shear-ratio" the phi where (AD)^1/2 =
    /// sin(phi), "chute-closures" its second CSV ("cases_csv") and per-case outcome, "delta-map"
    /// the closures' limits, the cap and the paper's points (docs/figures.md).
    nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

struct FiguresRun {
    std::vector<FigureData> figures;
    std::string manifest;   ///< figures.json, in the output folder: what scripts/plot-figures reads
};

/// Computes every figure's data and stages it in `out`: figNN-*.csv, the full outputs of each
/// scene run under runs/, and figures.json (its paths relative to its folder). Nothing is on disk
/// until the caller commits `out`, after plotting into out.staging(). `table` is the coefficient
/// table (every figure reads it); `scenes_dir` holds the paper-fig*.toml scenes; `full_table` is
/// the full-average table (FullAverageTable.hpp) Figures 13-16 read.
/// With `plots` false (--no-plot) the manifest's "png" entries are null: nothing will draw them.
/// `progress(done, total, what)` is called before each step.
FiguresRun make_figures(OutputSet& out, const std::string& table, const std::string& scenes_dir, bool plots = true,
                        const ProgressCallback& progress = {},
                        const std::string& full_table = {});

}  // namespace granflow::solvers
