#pragma once
// A thin wrapper of the HDF5 C library: every call is checked, and a failure names the file and
// the dataset or attribute. Every file granflow reads is a coefficient table, so a file that
// cannot be read as asked is a BadTable; a file that cannot be written is an OutputError.
// HDF5 headers stay out.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace granflow {

class Hdf5File {
public:
    /// Creates (truncates) a file for writing.
    static Hdf5File create(const std::string& path);
    /// Opens an existing file read-only. A missing or non-HDF5 file is a BadTable.
    static Hdf5File open_read(const std::string& path);

    Hdf5File(Hdf5File&&) noexcept;
    Hdf5File& operator=(Hdf5File&&) noexcept;
    ~Hdf5File();

    const std::string& path() const;

    /// Writes a dataset of the given shape (default: 1-D of data.size()).
    void write(const std::string& name, std::span<const double> data, std::vector<std::size_t> dims = {});
    void write(const std::string& name, std::span<const std::int64_t> data, std::vector<std::size_t> dims = {});
    void set_attribute(const std::string& name, double value);
    void set_attribute(const std::string& name, std::int64_t value);
    void set_attribute(const std::string& name, const std::string& value);

    bool has_dataset(const std::string& name) const;
    bool has_attribute(const std::string& name) const;
    std::vector<std::size_t> shape(const std::string& name) const;
    /// The datasets and the attributes of the root group, by name.
    std::vector<std::string> dataset_names() const;
    std::vector<std::string> attribute_names() const;
    /// Reads a floating-point dataset whole (converted to double).
    std::vector<double> read_double(const std::string& name) const;
    /// Reads an integer dataset whole (converted to int64).
    std::vector<std::int64_t> read_int(const std::string& name) const;
    double attribute_double(const std::string& name) const;
    std::int64_t attribute_int(const std::string& name) const;
    std::string attribute_string(const std::string& name) const;

    /// Flushes and closes; an OutputError if HDF5 reports a failure. The destructor closes silently.
    void close();

private:
    struct Impl;
    explicit Hdf5File(std::unique_ptr<Impl>);
    std::unique_ptr<Impl> impl_;
};

}  // namespace granflow
