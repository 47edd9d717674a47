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

/// Checks that `path` names a regular file of at most kMaxTableBytes that this process can open
/// for reading (opened without blocking, so a FIFO does not hang), and returns its size [bytes].
/// A BadTable names the path and what it is instead ("is a character device", "is a folder").
std::uint64_t check_table_file(const std::string& path);

/// The SHA-256 of a table file, lower-case hex, through check_table_file (GNU Nettle). A read
/// that fails or a file that changes size while read is a BadTable.
std::string table_sha256(const std::string& path);

}  // namespace granflow
