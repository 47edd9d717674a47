#pragma once
// A sweep's files (docs/sweeps.md): sweep.csv and sweep.h5 hold one row per finished case, the
// columns of sweep_columns(). sweep.h5 also holds what a resume or a merge needs to check that
// rows belong together: the fingerprint, the axes, the case count and the shard, and the run's
// record as in the single runs. Reading is read_table's (io/TableReader.hpp): in this process
// by default, in a child where the program chose so (the granflow CLI's --table-reader auto, its
// default, reads a sweep.h5, which has no checksum block, in a child); a damaged file is a
// BadInput naming it.
#include <string>
#include <vector>

#include "granflow/io/AtomicFile.hpp"
#include "granflow/io/TableReader.hpp"
#include "granflow/app/Sweeps.hpp"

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
/// each case in [0, cases) and in its shard, no case twice. A BadInput of `key` (the input the
/// file is: "--resume", "merge input 2") names the file and what is wrong. The reads run where
/// `isolation` says (read_table): Default is the program's choice, in-process unless it set
/// another; Child (and Auto, a sweep.h5 having no checksum block) bounds them in time and CPU.
SweepFile read_sweep(const std::string& path, TableIsolation isolation = TableIsolation::Default,
                     const std::string& key = "sweep file");

/// Where one run writes its sweep.csv and sweep.h5, and which sweep.h5 it may replace there: the
/// one it started from (`start`: the file it resumed, or none), or the one it wrote last; with
/// `overwrite`, any. Each write decides that under the folder's commit lock (OutputSet::commit),
/// so two runs into one folder cannot both think the folder theirs. A write that finds another
/// run's sweep.h5 commits into a new sibling folder instead, DIR-2 (or -3, …: the first name
/// that is free), and every later write of the run goes there too.
class SweepOutput {
public:
    SweepOutput(std::string dir, FileVersion start, bool overwrite);
    /// Writes the pair (write_sweep) into dir(); an OutputError if it cannot.
    void write(const SweepFile& head, const std::vector<SweepRow>& rows);
    /// The folder asked for, and the one the files are in now.
    const std::string& asked() const { return asked_; }
    const std::string& dir() const { return dir_; }
    /// True once another run's sweep.h5 in asked() sent the files to a sibling.
    bool moved() const { return dir_ != asked_; }

private:
    bool try_commit(const SweepFile& head, const std::vector<SweepRow>& rows);
    std::string asked_, dir_;
    FileVersion last_;
    bool overwrite_;
};

/// Joins the shards of one sweep: one fingerprint, the same case count, every case exactly once.
/// A BadInput of "merge input K" (K from 1: the part at fault) or "merge inputs" names the files
/// that disagree, the cases missing (the first ones and how many) or the case held twice and by
/// which files.
SweepFile merge_sweeps(const std::vector<SweepFile>& parts);

}  // namespace granflow::solvers
