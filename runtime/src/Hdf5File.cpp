#include "granflow/Hdf5File.hpp"

#include <hdf5.h>

#include <filesystem>
#include <mutex>

#include "granflow/Error.hpp"

namespace granflow {

namespace {

// The innermost message of HDF5's error stack, as " (message)", for our own error text; empty
// when HDF5 reported nothing (a missing dataset is our finding, not HDF5's).
std::string hdf5_message() {
    std::string msg;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
            if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
            return 0;
        },
        &msg);
    H5Eclear2(H5E_DEFAULT);
    return msg.empty() ? std::string() : " (" + msg + ")";
}

// "what", or "'object': what", with HDF5's own message.
std::string problem(const std::string& what, const std::string& object) {
    return (object.empty() ? what : "'" + object + "': " + what) + hdf5_message();
}

void quiet_hdf5() {
    static std::once_flag once;
    std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// Owns one HDF5 identifier.
class Id {
public:
    Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
    Id(const Id&) = delete;
    Id& operator=(const Id&) = delete;
    ~Id() {
        if (id_ >= 0) closer_(id_);
    }
    hid_t get() const { return id_; }
    bool ok() const { return id_ >= 0; }

private:
    hid_t id_;
    herr_t (*closer_)(hid_t);
};

std::vector<hsize_t> to_hsize(const std::vector<std::size_t>& dims, std::size_t n) {
    std::vector<hsize_t> h(dims.begin(), dims.end());
    if (h.empty()) h.push_back(n);
    return h;
}

}  // namespace

struct Hdf5File::Impl {
    std::string path;
    hid_t file = -1;

    // Every file granflow reads is a coefficient table: one it cannot read is a BadTable.
    [[noreturn]] void fail(const std::string& what, const std::string& object) const {
        throw BadTable(path, problem(what, object));
    }
    [[noreturn]] void fail_write(const std::string& what, const std::string& object) const {
        throw OutputError(path, problem(what, object));
    }

    template <class T>
    void write(const std::string& name, std::span<const T> data, const std::vector<std::size_t>& dims,
               hid_t memtype, hid_t filetype) {
        auto h = to_hsize(dims, data.size());
        std::size_t count = 1;
        for (auto d : h) count *= d;
        if (count != data.size())
            throw make_error("HDF5 file '", path, "', dataset '", name, "': shape holds ", count,
                             " values but ", data.size(), " were given");
        Id space(H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr), H5Sclose);
        if (!space.ok()) fail_write("cannot create dataspace", name);
        // One chunk with a Fletcher-32 checksum: a damaged byte fails the read, it is not served.
        Id plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        if (!plist.ok() || (count > 0 && (H5Pset_chunk(plist.get(), static_cast<int>(h.size()), h.data()) < 0 ||
                                          H5Pset_fletcher32(plist.get()) < 0)))
            fail_write("cannot set up checksummed storage", name);
        Id set(H5Dcreate2(file, name.c_str(), filetype, space.get(), H5P_DEFAULT, count > 0 ? plist.get() : H5P_DEFAULT,
                          H5P_DEFAULT),
               H5Dclose);
        if (!set.ok()) fail_write("cannot create dataset", name);
        if (H5Dwrite(set.get(), memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
            fail_write("cannot write dataset", name);
    }

    template <class T>
    std::vector<T> read(const std::string& name, hid_t memtype, H5T_class_t want, const char* kind) const {
        if (!exists(name)) fail("dataset is missing", name);
        Id set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
        if (!set.ok()) fail("cannot open dataset", name);
        Id type(H5Dget_type(set.get()), H5Tclose);
        if (!type.ok() || H5Tget_class(type.get()) != want || H5Tget_size(type.get()) != sizeof(T))
            throw BadTable(path, concat("dataset '", name, "': expected ", kind, " data of ", 8 * sizeof(T),
                                        " bits, found class ", static_cast<int>(H5Tget_class(type.get())), " of ",
                                        8 * H5Tget_size(type.get()), " bits"));
        const auto n = static_cast<std::size_t>(count(set.get(), name));
        std::vector<T> out(n);
        if (n > 0 && H5Dread(set.get(), memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
            fail("cannot read dataset (truncated or corrupted?)", name);
        return out;
    }

    bool exists(const std::string& name) const {
        const htri_t l = H5Lexists(file, name.c_str(), H5P_DEFAULT);
        if (l <= 0) return false;
        return H5Oexists_by_name(file, name.c_str(), H5P_DEFAULT) > 0;
    }

    hssize_t count(hid_t set, const std::string& name) const {
        Id space(H5Dget_space(set), H5Sclose);
        if (!space.ok()) fail("cannot read dataspace", name);
        const hssize_t n = H5Sget_simple_extent_npoints(space.get());
        if (n < 0) fail("cannot read dataspace", name);
        return n;
    }

    hid_t open_attr(const std::string& name) const {
        if (H5Aexists(file, name.c_str()) <= 0) fail("attribute is missing", name);
        const hid_t a = H5Aopen(file, name.c_str(), H5P_DEFAULT);
        if (a < 0) fail("cannot open attribute", name);
        return a;
    }

    template <class T>
    void set_scalar_attr(const std::string& name, hid_t type, const T& value) {
        Id space(H5Screate(H5S_SCALAR), H5Sclose);
        if (H5Aexists(file, name.c_str()) > 0) H5Adelete(file, name.c_str());
        Id attr(H5Acreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
        if (!attr.ok() || H5Awrite(attr.get(), type, &value) < 0) fail_write("cannot write attribute", name);
    }

    template <class T>
    T scalar_attr(const std::string& name, hid_t memtype, H5T_class_t want, const char* kind) const {
        Id attr(open_attr(name), H5Aclose);
        Id type(H5Aget_type(attr.get()), H5Tclose);
        if (H5Tget_class(type.get()) != want)
            throw BadTable(path, concat("attribute '", name, "': expected ", kind));
        T v{};
        if (H5Aread(attr.get(), memtype, &v) < 0) fail("cannot read attribute", name);
        return v;
    }
};

Hdf5File::Hdf5File(std::unique_ptr<Impl> p) : impl_(std::move(p)) {}
Hdf5File::Hdf5File(Hdf5File&&) noexcept = default;
Hdf5File& Hdf5File::operator=(Hdf5File&&) noexcept = default;
Hdf5File::~Hdf5File() {
    if (impl_ && impl_->file >= 0) H5Fclose(impl_->file);
}

Hdf5File Hdf5File::create(const std::string& path) {
    quiet_hdf5();
    auto p = std::make_unique<Impl>();
    p->path = path;
    p->file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (p->file < 0) p->fail_write("cannot create file", "");
    return Hdf5File(std::move(p));
}

Hdf5File Hdf5File::open_read(const std::string& path) {
    quiet_hdf5();
    auto p = std::make_unique<Impl>();
    p->path = path;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw BadTable(path, "does not exist or is not a regular file");
    if (H5Fis_hdf5(path.c_str()) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        throw BadTable(path, "not an HDF5 file (no HDF5 signature: wrong format or corrupted)");
    }
    p->file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (p->file < 0) p->fail("cannot open file (truncated or corrupted?)", "");
    return Hdf5File(std::move(p));
}

const std::string& Hdf5File::path() const { return impl_->path; }

void Hdf5File::write(const std::string& name, std::span<const double> data, std::vector<std::size_t> dims) {
    impl_->write(name, data, dims, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
}
void Hdf5File::write(const std::string& name, std::span<const std::int64_t> data, std::vector<std::size_t> dims) {
    impl_->write(name, data, dims, H5T_NATIVE_INT64, H5T_STD_I64LE);
}

void Hdf5File::set_attribute(const std::string& name, double value) {
    impl_->set_scalar_attr(name, H5T_NATIVE_DOUBLE, value);
}
void Hdf5File::set_attribute(const std::string& name, std::int64_t value) {
    impl_->set_scalar_attr(name, H5T_NATIVE_INT64, value);
}
void Hdf5File::set_attribute(const std::string& name, const std::string& value) {
    // Variable-length UTF-8: h5py reads it as str, not bytes.
    Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Id space(H5Screate(H5S_SCALAR), H5Sclose);
    hid_t f = impl_->file;
    if (H5Aexists(f, name.c_str()) > 0) H5Adelete(f, name.c_str());
    Id attr(H5Acreate2(f, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char* text = value.c_str();
    if (!attr.ok() || H5Awrite(attr.get(), type.get(), &text) < 0) impl_->fail_write("cannot write attribute", name);
}

bool Hdf5File::has_dataset(const std::string& name) const { return impl_->exists(name); }
bool Hdf5File::has_attribute(const std::string& name) const {
    return H5Aexists(impl_->file, name.c_str()) > 0;
}

std::vector<std::string> Hdf5File::dataset_names() const {
    std::vector<std::string> links;
    hsize_t at = 0;
    const herr_t st = H5Literate(
        impl_->file, H5_INDEX_NAME, H5_ITER_INC, &at,
        [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
            static_cast<std::vector<std::string>*>(out)->emplace_back(name);
            return 0;
        },
        &links);
    if (st < 0) impl_->fail("cannot list the root group", "");
    std::vector<std::string> names;
    for (auto& l : links) {
        H5O_info_t info;
        if (H5Oget_info_by_name2(impl_->file, l.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 &&
            info.type == H5O_TYPE_DATASET)
            names.push_back(std::move(l));
    }
    return names;
}

std::vector<std::string> Hdf5File::attribute_names() const {
    std::vector<std::string> names;
    hsize_t at = 0;
    const herr_t st = H5Aiterate2(
        impl_->file, H5_INDEX_NAME, H5_ITER_INC, &at,
        [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
            static_cast<std::vector<std::string>*>(out)->emplace_back(name);
            return 0;
        },
        &names);
    if (st < 0) impl_->fail("cannot list the attributes", "");
    return names;
}

std::vector<std::size_t> Hdf5File::shape(const std::string& name) const {
    if (!impl_->exists(name)) impl_->fail("dataset is missing", name);
    Id set(H5Dopen2(impl_->file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) impl_->fail("cannot open dataset", name);
    Id space(H5Dget_space(set.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) impl_->fail("cannot read dataspace", name);
    std::vector<hsize_t> d(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
    return {d.begin(), d.end()};
}

std::vector<double> Hdf5File::read_double(const std::string& name) const {
    return impl_->read<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, "floating-point");
}
std::vector<std::int64_t> Hdf5File::read_int(const std::string& name) const {
    return impl_->read<std::int64_t>(name, H5T_NATIVE_INT64, H5T_INTEGER, "integer");
}
double Hdf5File::attribute_double(const std::string& name) const {
    return impl_->scalar_attr<double>(name, H5T_NATIVE_DOUBLE, H5T_FLOAT, "a floating-point value");
}
std::int64_t Hdf5File::attribute_int(const std::string& name) const {
    return impl_->scalar_attr<std::int64_t>(name, H5T_NATIVE_INT64, H5T_INTEGER, "an integer value");
}
std::string Hdf5File::attribute_string(const std::string& name) const {
    Id attr(impl_->open_attr(name), H5Aclose);
    Id type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING)
        throw BadTable(impl_->path, concat("attribute '", name, "': expected a string"));
    if (H5Tis_variable_str(type.get()) > 0) {
        char* s = nullptr;
        Id mem(H5Tget_native_type(type.get(), H5T_DIR_DEFAULT), H5Tclose);
        if (H5Aread(attr.get(), mem.get(), &s) < 0 || !s) impl_->fail("cannot read attribute", name);
        std::string out(s);
        H5free_memory(s);
        return out;
    }
    const std::size_t n = H5Tget_size(type.get());
    std::string buf(n, '\0');
    if (H5Aread(attr.get(), type.get(), buf.data()) < 0) impl_->fail("cannot read attribute", name);
    buf.resize(buf.find('\0') == std::string::npos ? n : buf.find('\0'));
    return buf;
}

void Hdf5File::close() {
    if (impl_ && impl_->file >= 0) {
        const herr_t st = H5Fclose(impl_->file);
        impl_->file = -1;
        if (st < 0) impl_->fail_write("cannot close (flush) file", "");
    }
}

}  // namespace granflow
