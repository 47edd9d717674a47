#pragma once
// Sweeps (docs/sweeps.md): a grid of cases of one scene, run in one process on every core. A
// case is the scene with one "key=value" override per varied key; its row holds the varied
// values, a status, and every scalar of the case's summary.json. A case that fails records its
// error and the sweep goes on. The results are returned; SweepFiles.hpp writes and reads them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/base/Progress.hpp"
#include "granflow/app/Record.hpp"
#include "granflow/app/Scene.hpp"

namespace granflow::solvers {

/// The most cases a sweep holds, and the most shards it is split into.
inline constexpr std::int64_t kMaxSweepCases = 10'000'000;
inline constexpr std::int64_t kMaxShards = 1'000'000;

/// The whole text as a finite double (strtod, nothing left over), or nothing.
std::optional<double> exact_number(const std::string& text);

/// The values as numbers (exact_number each), or empty when one of them is not a number.
std::vector<double> numbers_of(const std::vector<std::string>& values);

/// One varied key: its values as --set takes them, and as numbers when every one is a number.
struct SweepAxis {
    std::string key;                  ///< "section.key"
    std::vector<std::string> values;  ///< each one TOML value (or a bare word), as --set key=value takes it
    std::vector<double> numbers;      ///< the same as numbers; empty when one of them is not a number
};

/// "KEY=a,b,c" (commas inside [...] or quotes do not split) or "KEY=start:stop:count[:log]"
/// (count >= 1 values, both ends included, log-spaced with ":log"). An Error names --vary.
SweepAxis parse_vary(const std::string& spec);

/// What a sweep runs: one scene with its --set overrides, and the axes. The cases are the
/// Cartesian product of the axes, numbered 0.. with the last axis fastest.
struct SweepPlan {
    std::string problem;           ///< "chute", "shear" or "coefficients" (A, A_normal, B, D at material.phi_deg)
    Scene base;                    ///< the scene with its --set overrides, its tables cached
    std::string scene_text;        ///< the scene's TOML text
    std::vector<SweepAxis> axes;
    std::string fingerprint;       ///< SHA-256 of all that fixes the results (below)
    RunRecord record;              ///< the base scene's record ("granflow sweep"), with the tables' checksums
    std::size_t size() const;
    /// The overrides of case i: "key=value", one per axis.
    std::vector<std::string> case_overrides(std::size_t i) const;
};

/// The number of cases of the axes, and the values of case i (one per axis, last axis fastest).
std::size_t case_count(const std::vector<SweepAxis>& axes);
std::vector<std::string> case_values(const std::vector<SweepAxis>& axes, std::size_t i);

/// The plan as the command line and Python make it: `problem` empty is found by sweep_problem()
/// from the scene, its --set overrides and the first value of each axis. `tables`: the cache its
/// tables are read through (the Python module's one cache); null, a cache of the plan's own.
SweepPlan plan_sweep(const std::string& problem, const std::string& scene_text, const std::string& source,
                     const std::vector<std::string>& overrides, const std::vector<SweepAxis>& axes,
                     std::shared_ptr<TableCache> tables = {});

/// The plan of a sweep of `problem` over the scene text (`source` names it, "<defaults>" for
/// none), its --set `overrides` and `axes`. Every axis value is tried on the scene alone first: an
/// unknown key, a value of the wrong type or out of the key's own range is an Error before any
/// case runs. Ranges that depend on other keys (delta against phi, nu0 < nu_inf with one of
/// them varied) fail their cases only. Every table a case can read (over the combinations of the
/// varied table keys) is loaded now. The fingerprint hashes the problem, the scene text, the
/// overrides, the axes, those tables' SHA-256 and the granflow version.
SweepPlan make_sweep_plan(const std::string& problem, const std::string& scene_text, const std::string& source,
                          const std::vector<std::string>& overrides, const std::vector<SweepAxis>& axes,
                          std::shared_ptr<TableCache> tables = {});

/// The problem to sweep: `given` ("chute", "shear" or "coefficients", named --problem in errors) or, when empty,
/// the one of [chute] and [shear] the scene sets keys of; an Error when it sets both or neither.
std::string sweep_problem(const Scene& s, const std::string& given);

/// One case's outcome. `values` holds the scalars of its summary.json, flattened ("a_Pa",
/// "error.A"): numbers, or strings; arrays as JSON text. Empty when it failed. The scene, its
/// inputs and the record are not among them: the varied inputs are columns of their own.
struct SweepRow {
    std::int64_t index = 0;
    std::string status;      ///< "ok" or "failed"
    std::string error_kind;  ///< "" or the Error's kind: BadInput, NoConvergence, BadTable, ...
    std::string error;       ///< "" or the whole message
    nlohmann::ordered_json values = nlohmann::ordered_json::object();
};

/// Runs case i of the plan; a failure is a row with its error, not an exception.
SweepRow run_case(const SweepPlan& plan, std::size_t i);

/// The rows as columns, the table users see in sweep.csv, sweep.h5 and Python: "case", one per
/// varied key, "status", "error_kind", "error", then the summary's scalars in the order first met
/// (a number column is NaN, a text column "", in a row that lacks it).
struct SweepColumn {
    std::string name;
    bool text = false;
    std::vector<double> numbers;
    std::vector<std::string> texts;
};
/// `schema` ([name, is text]) puts those columns in first, in its order, even where no row has
/// a value (a file's columns through a resume or a merge).
std::vector<SweepColumn> sweep_columns(const std::vector<SweepAxis>& axes, const std::vector<SweepRow>& rows,
                                       const std::vector<std::pair<std::string, bool>>& schema = {});

/// The shortest text that reads back as v (std::to_chars): 18.88, not 18.879999999999999.
std::string shortest_text(double v);

/// Which cases one process runs: those with i % shards == shard - 1.
struct Shard {
    int shard = 1, shards = 1;
    bool has(std::size_t i) const { return static_cast<int>(i % static_cast<std::size_t>(shards)) == shard - 1; }
    /// How many of the cases 0..n-1 it runs.
    std::size_t count(std::size_t n) const {
        const auto N = static_cast<std::size_t>(shards), K = static_cast<std::size_t>(shard - 1);
        return n / N + (K < n % N ? 1 : 0);
    }
};
/// Parses "K/N" with 1 <= K <= N <= 1e6; an Error names --shard.
Shard parse_shard(const std::string& text);

/// A sweep's progress: done, total and failed count this run's cases (the skipped ones not counted).
using SweepProgress = Progress;

struct SweepOptions {
    int threads = 0;                  ///< 0: every core
    Shard shard;
    std::vector<SweepRow> done;       ///< rows already finished (--resume): kept, not rerun
    const std::atomic<bool>* stop = nullptr;  ///< once true, no new case starts (Ctrl-C)
    /// Called in the calling thread about ten times a second, and once at the end.
    ProgressCallback on_progress;
    /// Called in the calling thread every `checkpoint_s` seconds with every finished row so far
    /// (sorted by case); an exception from it stops the sweep and is rethrown.
    double checkpoint_s = 0;
    std::function<void(const std::vector<SweepRow>&)> on_checkpoint;
};

struct SweepOutcome {
    std::vector<SweepRow> rows;  ///< every finished row of the shard, the kept ones too, by case
    std::size_t ran = 0;         ///< cases run now
    bool complete = false;       ///< every case of the shard has a row
    double seconds = 0;          ///< wall time of this run
    int threads = 0;
};

/// Runs the shard's cases that have no row yet on `threads` threads.
SweepOutcome run_sweep(const SweepPlan& plan, const SweepOptions& options);

}  // namespace granflow::solvers
