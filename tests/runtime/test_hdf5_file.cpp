// The HDF5 wrapper: round trips, and clear errors (never a crash) for missing, corrupted and
// truncated files and missing or mistyped datasets.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "granflow/Error.hpp"
#include "granflow/Hdf5File.hpp"
#include "../common/TestSupport.hpp"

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
