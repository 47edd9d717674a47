#pragma once
// The one checked open of a table file, for every reader: the HDF5 loaders, `tablegen verify`,
// the record's checksum. A device (/dev/zero, /dev/urandom), a FIFO, a folder or a file larger
// than any table is refused here, at once, before anything reads it (a checksum of /dev/zero
// never ends). The shipped tables' known SHA-256 is in DataFiles.hpp.
#include <cstdint>
#include <string>

namespace granflow {

/// The largest table file a reader opens [bytes]: the shipped ones are 0.5 and 2.1 MB.
inline constexpr std::uint64_t kMaxTableBytes = std::uint64_t{1} << 30;

/// Checks that `path` names a regular, non-empty file of at most kMaxTableBytes that this process
/// can open for reading (opened without blocking, so a FIFO does not hang), and returns its size
/// [bytes]. Otherwise a BadInput of the key "table" names the path and what it is ("is a
/// character device", "is a folder", "does not exist"): a path that names no table file is the
/// user's input (exit 2 in granflow), where a file that is damaged is a BadTable. The readers
/// call it in the calling process, before any child reads the file.
std::uint64_t check_table_file(const std::string& path);

/// The SHA-256 of a table file, lower-case hex, through the same checks (an empty file has one);
/// GNU Nettle. A read that fails or a file that changes size while read is a BadTable.
std::string table_sha256(const std::string& path);

}  // namespace granflow
