#pragma once
// A sweep's files (docs/sweeps.md): sweep.csv and sweep.h5 hold one row per finished case, the
// columns of sweep_columns(). sweep.h5 also holds what a resume or a merge needs to check that
// rows belong together: the fingerprint, the axes, the case count and the shard, and the run's
// record as in the single runs. Reading is in a child process (read_in_child): a damaged file is
// an Error naming it, never a crash.
#include <string>
#include <vector>

#include "granflow/AtomicFile.hpp"
#include "granflow/solvers/Sweeps.hpp"

namespace granflow::solvers {

/// What a sweep file says about itself, and its rows.
struct SweepFile {
    std::string path;
    std::string problem, fingerprint;
    std::int64_t cases = 0;     ///< in the whole sweep, every shard
    Shard shard;
    bool complete = false;      ///< every case of its shard has a row
    std::vector<SweepAxis> axes;
    /// The columns it holds, [name, is text], in order: kept through a resume or a merge even
    /// where no row has a value (empty for a new sweep).
    std::vector<std::pair<std::string, bool>> columns;
    std::string record_json;    ///< the record of the run that wrote it
    std::vector<SweepRow> rows; ///< by case
};

/// The header of a plan's files.
SweepFile sweep_header(const SweepPlan& plan, const Shard& shard);

/// sweep.csv and sweep.h5 (prefix + name) of `rows` into the set, with `head`'s fields
/// (complete is set from the rows).
void write_sweep(OutputSet& out, const SweepFile& head, const std::vector<SweepRow>& rows, const std::string& prefix = "");

/// The CSV text of the columns (RFC 4180 quoting; numbers in their shortest exact form, "nan"
/// where absent).
std::string sweep_csv(const std::vector<SweepColumn>& columns);

/// Reads a sweep.h5 and checks it: its attributes, every column's length (before it is read),
/// each case in [0, cases) and in its shard, no case twice. An Error names the file and what
/// is wrong; the read runs in a child process, bounded in time and CPU.
SweepFile read_sweep(const std::string& path);

/// Joins the shards of one sweep: one fingerprint, the same case count, every case exactly once.
/// An Error names the files that disagree, the cases missing (the first ones and how many) or
/// the case held twice and by which files.
SweepFile merge_sweeps(const std::vector<SweepFile>& parts);

}  // namespace granflow::solvers
