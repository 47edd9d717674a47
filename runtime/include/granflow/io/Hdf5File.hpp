#pragma once
// A thin wrapper of the HDF5 C library: every call is checked, and a failure names the file and
// the dataset or attribute. Every file granflow reads is a coefficient table, so a file that
// cannot be read as asked is a BadTable; a file that cannot be written is an OutputError.
// HDF5 headers stay out.
//
// HDF5's automatic error printing is off for each call into it, in the calling thread only, and
// the thread's own setting is back before the call returns (docs/cpp.md).
//
// Writing: the file is built in memory and written to the disk by close() with POSIX calls, so a
// full disk is an OutputError with the system's reason and leaves HDF5 with nothing open.
// Reading a table: read_table() (TableReader.hpp) checks the file's checksum block first, then
// reads it here or, as an explicit option, in a child process (read_in_child below), since
// libhdf5 trusts the (unchecksummed) metadata of a file and can crash or loop on a flipped bit.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "granflow/io/TableReader.hpp"

namespace granflow {

class Hdf5File final : public TableReader {
public:
    /// Whether a file written starts with granflow's checksum block (TableFile.hpp): tables do.
    enum class Checksum { None, Block };
    /// Creates (truncates) a file for writing; its contents reach the disk at close(), after a
    /// checksum block of them if asked (a 512-byte HDF5 user block).
    static Hdf5File create(const std::string& path, Checksum checksum = Checksum::None);
    /// Opens an existing file read-only. A missing or non-HDF5 file is a BadTable.
    static Hdf5File open_read(const std::string& path);

    Hdf5File(Hdf5File&&) noexcept;
    Hdf5File& operator=(Hdf5File&&) noexcept;
    ~Hdf5File() override;

    const std::string& path() const override;

    /// Writes a dataset of the given shape (default: 1-D of data.size()).
    void write(const std::string& name, std::span<const double> data, std::vector<std::size_t> dims = {});
    void write(const std::string& name, std::span<const std::int64_t> data, std::vector<std::size_t> dims = {});
    /// A 1-D dataset of strings (variable-length UTF-8; h5py 3 reads bytes, `.asstr()` decodes).
    void write(const std::string& name, std::span<const std::string> data);
    void set_attribute(const std::string& name, double value);
    void set_attribute(const std::string& name, std::int64_t value);
    void set_attribute(const std::string& name, const std::string& value);

    /// Whether the root group holds it; a lookup that fails (a damaged group) is a BadTable.
    bool has_dataset(const std::string& name) const override;
    bool has_attribute(const std::string& name) const override;
    /// The dimensions as stored (read before any data: a damaged one can claim 2^64 - 1).
    std::vector<std::size_t> shape(const std::string& name) const override;
    /// The datasets and the attributes of the root group, by name.
    std::vector<std::string> dataset_names() const override;
    std::vector<std::string> attribute_names() const override;
    /// Reads a floating-point dataset whole (converted to double). A dataset of more than
    /// kMaxReadBytes is refused before anything is allocated.
    std::vector<double> read_double(const std::string& name) const override;
    /// Reads an integer dataset whole (converted to int64).
    std::vector<std::int64_t> read_int(const std::string& name) const override;
    /// Reads a 1-D dataset of strings (fixed- or variable-length) whole; each is cut at kMaxStringBytes.
    std::vector<std::string> read_strings(const std::string& name) const override;
    /// Attributes hold one value: a scalar of the expected class and size, checked before the
    /// read. A string is at most kMaxStringBytes.
    double attribute_double(const std::string& name) const override;
    std::int64_t attribute_int(const std::string& name) const override;
    std::string attribute_string(const std::string& name) const override;

    /// Writes the file to the disk and closes it; an OutputError naming path() with the system's
    /// reason ("No space left on device") if that fails. The destructor closes silently.
    void close();

    /// The largest dataset granflow reads [bytes]: more is a damaged dataspace, not data.
    static constexpr std::uint64_t kMaxReadBytes = std::uint64_t{1} << 30;
    /// The longest string attribute granflow reads [bytes].
    static constexpr std::size_t kMaxStringBytes = std::size_t{1} << 20;

private:
    struct Impl;
    explicit Hdf5File(std::unique_ptr<Impl>);
    std::unique_ptr<Impl> impl_;
};

/// Numbers, strings and arrays in order, as bytes: what a reading child sends back (the record of
/// read_table's replay, TableReader.cpp; and the sweep files' reader, solvers' SweepFiles.cpp).
class ByteWriter {
public:
    void put(std::int64_t v);
    void put(double v);
    void put(const std::string& s);
    void put(std::span<const double> v);
    void put(std::span<const std::int64_t> v);
    const std::string& bytes() const { return bytes_; }

private:
    void raw(const void* p, std::size_t n);
    std::string bytes_;
};

/// Reads what a ByteWriter wrote, in the same order; a short stream is an Error.
class ByteReader {
public:
    explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
    std::int64_t get_int();
    double get_double();
    std::string get_string();
    std::vector<double> get_doubles();
    std::vector<std::int64_t> get_ints();

private:
    void raw(void* p, std::size_t n);
    std::size_t count(std::size_t element_size);
    const std::string& bytes_;
    std::size_t at_ = 0;
};

/// Runs `read` (which opens `path` with Hdf5File and returns what it read, as ByteWriter bytes)
/// in a child process and returns its bytes. It forks: only read_table() with
/// TableIsolation::Child (an explicit choice, the tools') and the tools call it. A granflow::Error that `read` throws is thrown here
/// with its kind and text (a BadTable with its file and problem). A child that dies of a signal
/// (libhdf5 crashing on damaged metadata), uses more than kChildCpuSeconds of CPU time (libhdf5
/// looping) or runs longer than kChildWallSeconds is a BadTable naming `path`. Where no child can
/// be made (fork fails), `read` runs in this process.
std::string read_in_child(const std::string& path, const std::function<std::string()>& read);

/// The bounds of read_in_child: reading the shipped table takes a few ms.
inline constexpr int kChildCpuSeconds = 2;
inline constexpr int kChildWallSeconds = 30;

}  // namespace granflow
