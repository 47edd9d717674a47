#pragma once
// The one checked open of a table file, for every reader: the HDF5 loaders, `tablegen verify`,
// the record's checksum. A device (/dev/zero, /dev/urandom), a FIFO, a folder or a file larger
// than any table is refused here, at once, before anything reads it (a checksum of /dev/zero
// never ends). The shipped tables' known SHA-256 is in DataFiles.hpp.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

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

/// The user block tablegen writes before a table's HDF5 data [bytes] (docs/table-format.md): the
/// text "granflow-table-checksum 1\n", "sha256 " and the 64 lower-case hex digits of the SHA-256
/// of every byte after the block, "\n", then NUL bytes to the end of the block. HDF5 itself skips
/// a user block (the superblock follows it); h5py, h5dump and HDF5's tools read such a file as any.
inline constexpr std::size_t kChecksumBlockBytes = 512;

/// The checksum block for a file whose bytes after the block are `rest`.
std::string checksum_block(std::string_view rest);

/// What a table file's checksum block says of the rest.
struct TableChecksum {
    enum class State { None, Verified, Mismatch };
    State state = State::None;
    std::string problem;  ///< Mismatch: the BadTable text verify_table_checksum throws
};

/// check_table_file, then the start of the file, with plain reads, before any HDF5 call: None,
/// Verified or Mismatch (below); a start that is neither the HDF5 signature nor a whole checksum
/// block followed by one is a BadTable.
TableChecksum check_table_checksum(const std::string& path);

/// check_table_checksum, with a Mismatch a BadTable:
///   - the HDF5 signature at byte 0: no checksum block (a table written before blocks, or by
///     another tool): false, and the loaders' checks are all there is;
///   - a checksum block: the SHA-256 of the rest must be the one it holds, and the HDF5 signature
///     must follow it: true; else a BadTable saying the file was damaged or edited by a tool that
///     did not recompute the block (h5py in 'a' mode keeps the block and changes the rest);
///   - anything else (a damaged block, another program's user block, not HDF5): a BadTable.
bool verify_table_checksum(const std::string& path);

/// The SHA-256 of a table file, lower-case hex, through the same checks (an empty file has one);
/// GNU Nettle. A read that fails or a file that changes size while read is a BadTable.
std::string table_sha256(const std::string& path);

}  // namespace granflow
