#pragma once
// Reading a table file, in this process or in a child (issue 25 §5): the one generic reader.
//
// A loader writes its reads once, against TableReader (the read side of Hdf5File). read_table()
// runs them on the file in this process by default. With TableIsolation::Child it runs them in a
// child process (read_in_child, Hdf5File.hpp) against a reader that records every answer, sends
// the record back, and runs them again here against the record: the same code, the same answers,
// the same errors, and no serializer per table kind.
//
// Before either, the file is checked with plain reads (TableFile.hpp): what it is, and its
// checksum block, so that a table tablegen wrote and something damaged since is refused before
// libhdf5 parses a byte of it.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "granflow/io/TableFile.hpp"

namespace granflow {

/// The reads granflow makes of an HDF5 table's root group (Hdf5File's read side; the replay of a
/// child's record). Every failure is a granflow::Error, a damaged file a BadTable naming it.
class TableReader {
public:
    virtual ~TableReader() = default;
    virtual const std::string& path() const = 0;
    virtual bool has_dataset(const std::string& name) const = 0;
    virtual bool has_attribute(const std::string& name) const = 0;
    virtual std::vector<std::size_t> shape(const std::string& name) const = 0;
    virtual std::vector<std::string> dataset_names() const = 0;
    virtual std::vector<std::string> attribute_names() const = 0;
    virtual std::vector<double> read_double(const std::string& name) const = 0;
    virtual std::vector<std::int64_t> read_int(const std::string& name) const = 0;
    virtual std::vector<std::string> read_strings(const std::string& name) const = 0;
    virtual double attribute_double(const std::string& name) const = 0;
    virtual std::int64_t attribute_int(const std::string& name) const = 0;
    virtual std::string attribute_string(const std::string& name) const = 0;
};

/// Where a table's HDF5 reads run.
///   InProcess  here, in the calling thread: the libraries' default. A table with a checksum
///              block is verified first, so only a file made to pass it (not damage) reaches
///              libhdf5; a table without one is parsed as it is (the loaders' row checks apply).
///   Child      in a child process with bounded time (read_in_child): a crash or loop of
///              libhdf5 on damaged metadata is a BadTable. It forks: for the command-line tools,
///              not for a library inside an MPI or multi-threaded host (docs/cpp.md).
///   Auto       InProcess when the file's checksum block verified, Child when it has none.
///   Default    the process's choice (default_table_isolation()).
enum class TableIsolation { Default, InProcess, Child, Auto };

/// The isolation that TableIsolation::Default stands for: InProcess unless the program chose
/// otherwise with set_default_table_isolation(). The only process-wide setting of granflow's own;
/// no library call sets it (the command-line tools do, from their --table-reader option).
TableIsolation default_table_isolation();
/// Sets it (not Default); atomic, for a program's main() before it loads anything.
void set_default_table_isolation(TableIsolation isolation);

/// "in-process", "child", "auto" (and "default"): the CLI's words for each.
const char* isolation_name(TableIsolation isolation);
/// Parses one of those; a BadInput naming `key` and the allowed values otherwise.
TableIsolation parse_isolation(const std::string& text, const std::string& key = "table_reader");

/// What read_table does with a checksum block that does not match: Refuse (a BadTable, before
/// libhdf5 sees the file: the loaders) or Report (return it, and read the file anyway, in a child
/// unless the caller asked for InProcess: `tablegen verify`, which then checks every value too).
enum class OnMismatch { Refuse, Report };

/// Checks `path` (check_table_file, then its checksum block: check_table_checksum), then runs
/// `read` on it where `isolation` says. `read` must make the same calls given the same answers
/// (it is run twice with Child: recording there, replaying here); it may throw, and what it throws
/// reaches the caller with its kind and fields. Returns what the checksum block said.
TableChecksum read_table(const std::string& path, TableIsolation isolation,
                         const std::function<void(const TableReader&)>& read, OnMismatch on_mismatch = OnMismatch::Refuse);

}  // namespace granflow
