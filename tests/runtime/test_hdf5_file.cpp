// The HDF5 wrapper: round trips, and clear errors (never a crash) for missing, corrupted and
// truncated files, missing or mistyped datasets, damaged dataspaces and lookups, a full disk, and
// a reading child that crashes or loops.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "granflow/base/Error.hpp"
#include "granflow/io/Hdf5File.hpp"
#include "../common/TestSupport.hpp"
#include "../tablegen/full_disk.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {
using test::expect_error;
using test::TempDir;

std::string write_sample(const fs::path& dir) {
    const std::string p = (dir / "s.h5").string();
    Hdf5File f = Hdf5File::create(p);
    std::vector<double> v(1000);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.5 * static_cast<double>(i);
    f.write("x", v);
    f.write("m", std::vector<double>(12, 1.0), {2, 2, 3});
    f.write("n", std::vector<std::int64_t>{1, 2, 3});
    f.set_attribute("s", std::string("hello"));
    f.set_attribute("d", 2.5);
    f.set_attribute("i", std::int64_t{7});
    f.close();
    return p;
}
}  // namespace

TEST(Hdf5File, RoundTrip) {
    TempDir d;
    const Hdf5File f = Hdf5File::open_read(write_sample(d.path));
    EXPECT_EQ(f.read_double("x")[999], 499.5);
    EXPECT_EQ(f.shape("m"), (std::vector<std::size_t>{2, 2, 3}));
    EXPECT_EQ(f.read_int("n"), (std::vector<std::int64_t>{1, 2, 3}));
    EXPECT_EQ(f.attribute_string("s"), "hello");
    EXPECT_EQ(f.attribute_double("d"), 2.5);
    EXPECT_EQ(f.attribute_int("i"), 7);
    EXPECT_TRUE(f.has_dataset("x"));
    EXPECT_FALSE(f.has_dataset("y"));
    EXPECT_EQ(f.dataset_names(), (std::vector<std::string>{"m", "n", "x"}));
    EXPECT_EQ(f.attribute_names(), (std::vector<std::string>{"d", "i", "s"}));
}

TEST(Hdf5File, ClearErrorsForBadFiles) {
    TempDir d;
    expect_error([&] { Hdf5File::open_read((d.path / "none.h5").string()); }, "does not exist");
    const auto junk = (d.path / "junk.h5").string();
    {
        std::ofstream o(junk, std::ios::binary);
        std::mt19937 g(3);
        for (int i = 0; i < 5000; ++i) o.put(static_cast<char>(g()));
    }
    expect_error([&] { Hdf5File::open_read(junk); }, "not an HDF5 file");
    // Truncated: the signature survives but the data do not.
    const auto good = write_sample(d.path);
    const auto cut = (d.path / "cut.h5").string();
    fs::copy_file(good, cut);
    fs::resize_file(cut, fs::file_size(good) / 2);
    expect_error(
        [&] {
            const Hdf5File f = Hdf5File::open_read(cut);
            f.read_double("x");
            f.read_double("m");
        },
        cut);
}

TEST(Hdf5File, ErrorsNameTheDataset) {
    TempDir d;
    const std::string path = write_sample(d.path);
    const Hdf5File f = Hdf5File::open_read(path);
    expect_error([&] { f.read_double("missing"); }, "'missing': dataset is missing");
    expect_error([&] { f.read_double("n"); }, "dataset 'n': expected floating-point data");
    expect_error([&] { f.attribute_string("d"); }, "attribute 'd': expected a string");
    expect_error([&] { f.attribute_int("nope"); }, "'nope': attribute is missing");
    // A file granflow reads is a table: a failure to read it is a BadTable naming the file.
    try {
        f.read_int("x");
        ADD_FAILURE();
    } catch (const BadTable& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.problem(), "dataset 'x': expected integer data of 64 bits, found class 1 of 64 bits");
    }
}

TEST(Hdf5File, AFileThatCannotBeWrittenIsAnOutputError) {
    TempDir d;
    const std::string path = (d.path / "no" / "such" / "dir.h5").string();
    try {
        Hdf5File::create(path);
        ADD_FAILURE();
    } catch (const OutputError& e) {
        EXPECT_EQ(e.path(), path);
        EXPECT_NE(std::string(e.what()).find("cannot write '" + path + "': cannot create file"), std::string::npos)
            << e.what();
    }
}

namespace {

// Runs Python with h5py and numpy as np on `code`; the test fails if it does.
void python(const std::string& code) {
    const auto r = test::run_command("/usr/bin/python3 -c \"import h5py, numpy as np, struct\n" + code + "\"");
    ASSERT_EQ(r.status, 0) << r.out;
}

// Sets both the size and the maximum size of 1-D dataset `name` to `n` in the file's bytes: the
// dataspace message (rank 1: size, then maximum) of its object header, found by h5py's address.
void set_stored_length(const std::string& path, const std::string& name, std::uint64_t n) {
    python("f = h5py.File('" + path + "', 'r'); ds = f['" + name + "']; at = h5py.h5o.get_info(ds.id).addr; m = ds.shape[0]\n"
           "f.close(); b = bytearray(open('" + path + "', 'rb').read())\n"
           "k = b.find(struct.pack('<QQ', m, m), at, at + 512); assert k > 0\n"
           "b[k:k + 16] = struct.pack('<QQ', " + std::to_string(n) + ", " + std::to_string(n) + ")\n"
           "open('" + path + "', 'wb').write(b)");
}

}  // namespace

TEST(Hdf5File, ADamagedDataspaceIsRefusedBeforeAnythingIsAllocated) {
    TempDir d;
    const std::string path = write_sample(d.path);
    set_stored_length(path, "x", std::uint64_t{1} << 32);
    const Hdf5File f = Hdf5File::open_read(path);
    EXPECT_EQ(f.shape("x"), (std::vector<std::size_t>{std::size_t{1} << 32}));
    try {
        f.read_double("x");
        ADD_FAILURE() << "read 2^32 doubles";
    } catch (const BadTable& e) {
        EXPECT_EQ(e.problem(), "dataset 'x' has 4294967296 elements, more than the 134217728 that granflow reads (a "
                               "damaged dataspace?)");
    }
}

TEST(Hdf5File, AnAttributeHoldsOneValueOfItsTypeCheckedBeforeTheRead) {
    TempDir d;
    const std::string path = write_sample(d.path);
    // An array where one value belongs: H5Aread would write all three into room for one.
    python("f = h5py.File('" + path + "', 'a'); f.attrs['i'] = np.array([1, 2, 3], dtype='int64'); "
           "f.attrs['d'] = np.array([1.0, 2.0]); f.attrs['s'] = np.array([b'a', b'b']); f.attrs['fixed'] = np.bytes_(b'pq')");
    const Hdf5File f = Hdf5File::open_read(path);
    expect_error([&] { f.attribute_int("i"); }, "attribute 'i': expected one value, found 3");
    expect_error([&] { f.attribute_double("d"); }, "attribute 'd': expected one value, found 2");
    expect_error([&] { f.attribute_string("s"); }, "attribute 's': expected one value, found 2");
    EXPECT_EQ(f.attribute_string("fixed"), "pq");  // a fixed-length string reads as well
}

TEST(Hdf5File, ALookupThatFailsIsNotAMissingDataset) {
    // The root group's symbol table (SNOD) or its name heap (HEAP) damaged: before, 'x' was
    // "missing", the message a failed allocation also gave under ASan.
    TempDir d;
    const std::string good = write_sample(d.path);
    std::string bytes;
    {
        std::ifstream in(good, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    for (const std::string sig : {"SNOD", "HEAP"}) {
        std::string b = bytes;
        const auto at = b.find(sig);
        ASSERT_NE(at, std::string::npos) << sig;
        b[at + 3] = 'X';
        const std::string path = (d.path / (sig + ".h5")).string();
        std::ofstream(path, std::ios::binary) << b;
        const Hdf5File f = Hdf5File::open_read(path);
        for (const auto& read : std::vector<std::function<void()>>{[&] { f.has_dataset("x"); }, [&] { f.read_double("x"); }})
            expect_error(read, "'x': cannot look it up in the root group (corrupted?)");
    }
}

TEST(Hdf5File, AFullDiskIsOneLineNamingTheFileAndHdf5ExitsCleanly) {
    // Before: "cannot close (flush) file (file write failed: time = ...\n, filename = ...)", then
    // SIGSEGV in HDF5's atexit handler (the file id a failed H5Fclose left behind).
    const int tried = test::for_each_full_disk([&](const test::FullDisk& disk) {
        const std::string path = (disk.dir.path / "big.h5").string();
        const auto [status, said] = disk.run_full([&]() -> std::string {
            try {
                Hdf5File f = Hdf5File::create(path);
                f.write("x", std::vector<double>(200000, 0.5));  // 1.6 MB
                f.set_attribute("s", std::string("text"));
                f.close();
                return "no error";
            } catch (const OutputError& e) {
                return e.path() + "\n" + e.what();
            } catch (const std::exception& e) {
                return std::string("not an OutputError: ") + e.what();
            }
        });
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << disk.name() << ": " << test::describe_status(status);
        EXPECT_EQ(said, path + "\ncannot write '" + path + "': " + disk.reason()) << disk.name();
    });
    if (tried == 0) GTEST_SKIP() << "no full disk could be made";
}

TEST(Hdf5File, AFileIsWrittenWholeAtCloseAndByTheDestructor) {
    TempDir d;
    const std::string a = (d.path / "a.h5").string(), b = (d.path / "b.h5").string();
    {
        Hdf5File f = Hdf5File::create(a);
        f.write("x", std::vector<double>{1, 2, 3});
        EXPECT_EQ(fs::file_size(a), 0u);  // built in memory until close()
        f.close();
        EXPECT_GT(fs::file_size(a), 0u);
        f.close();  // a second close does nothing
    }
    {
        Hdf5File f = Hdf5File::create(b);
        f.write("x", std::vector<double>{4, 5});
    }  // the destructor writes it, silently
    EXPECT_EQ(Hdf5File::open_read(a).read_double("x"), (std::vector<double>{1, 2, 3}));
    EXPECT_EQ(Hdf5File::open_read(b).read_double("x"), (std::vector<double>{4, 5}));
    const auto r = test::run_command("/usr/bin/python3 -c \"import h5py; print(list(h5py.File('" + a + "')['x'][:]))\"");
    EXPECT_EQ(r.out, "[1.0, 2.0, 3.0]\n");  // another reader sees the same file
}

TEST(Hdf5File, AReadingChildThatCrashesLoopsOrThrowsIsABadTable) {
    using clock = std::chrono::steady_clock;
    const std::string path = "/some/table.h5";
    ByteWriter w;
    w.put(std::vector<double>{1.5, 2.5});
    w.put(std::string("text"));
    const std::string back = read_in_child(path, [&] { return w.bytes(); });
    ByteReader r(back);
    EXPECT_EQ(r.get_doubles(), (std::vector<double>{1.5, 2.5}));
    EXPECT_EQ(r.get_string(), "text");
    EXPECT_THROW(r.get_int(), Error);  // past the end
    auto problem_of = [&](const std::function<std::string()>& read) -> std::string {
        try {
            read_in_child(path, read);
        } catch (const BadTable& e) {
            EXPECT_EQ(e.file(), path);
            return e.problem();
        }
        return "no BadTable";
    };
    EXPECT_EQ(problem_of([&]() -> std::string { throw BadTable(path, "'A': dataset is missing"); }),
              "'A': dataset is missing");
    EXPECT_EQ(problem_of([]() -> std::string { throw std::bad_alloc(); }), "out of memory reading it");
    EXPECT_EQ(problem_of([]() -> std::string {
                  ::raise(SIGSEGV);
                  return "";
              }),
              "the HDF5 library crashed reading it (Segmentation fault); the file is corrupted");
    EXPECT_EQ(problem_of([]() -> std::string {
                  std::fputs("free(): invalid pointer\n", stderr);
                  std::abort();
              }),
              "the HDF5 library crashed reading it (Aborted; it said: free(): invalid pointer); the file is corrupted");
    const auto t0 = clock::now();
    EXPECT_EQ(problem_of([]() -> std::string {
                  static std::atomic<unsigned long> spins{0};
                  for (;;) spins.fetch_add(1, std::memory_order_relaxed);  // as libhdf5 on a damaged heap
              }),
              "reading it used more than 2 s of CPU time (the HDF5 library loops on damaged metadata); the file is "
              "corrupted");
    EXPECT_LT(std::chrono::duration<double>(clock::now() - t0).count(), 10.0);
    // Another kind keeps its kind.
    try {
        read_in_child(path, []() -> std::string { throw BadInput("degree", "0", "[1, 9]"); });
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::BadInput);
        EXPECT_STREQ(e.what(), "degree = 0 is outside the allowed range [1, 9]");
    }
}
