// read_sweep through read_table (issue 25 §5): a library read of a sweep.h5 runs in this process
// (no fork, counted by pthread_atfork) and reads the same rows as one in a child; a sweep.h5,
// having no checksum block, is read in a child under Auto (the CLI's default). The refusals of
// read_sweep and merge_sweeps are BadInputs of the input they are about (issue 25 §8).
#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <fstream>
#include <string>

#include "../common/TestSupport.hpp"
#include "ExpectBadInput.hpp"
#include "granflow/app/SweepFiles.hpp"
#include "granflow/app/Sweeps.hpp"
#include "granflow/io/TableReader.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

std::atomic<int> g_forks{0};
void count_fork() { ++g_forks; }

// DIR/sweep.h5 of a small chute sweep with one failed case (wall friction 18 deg at phi 20).
std::string write_small_sweep(const test::TempDir& dir) {
    std::vector<SweepAxis> axes{parse_vary("chute.wall_friction_deg=18,18.8"), parse_vary("model.average=first-order,full")};
    const SweepPlan p =
        make_sweep_plan("chute", "[material]\nphi_deg = 20.0\n[chute]\nhalf_width_d = 10.0\n", "<test>", {}, axes);
    OutputSet out(dir.path.string());
    write_sweep(out, sweep_header(p, {}), run_sweep(p, {}).rows);
    out.commit();
    return (dir.path / "sweep.h5").string();
}

void expect_same(const SweepFile& a, const SweepFile& b) {
    EXPECT_EQ(a.problem, b.problem);
    EXPECT_EQ(a.fingerprint, b.fingerprint);
    EXPECT_EQ(a.cases, b.cases);
    EXPECT_EQ(a.complete, b.complete);
    EXPECT_EQ(a.columns, b.columns);
    EXPECT_EQ(a.record_json, b.record_json);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
        EXPECT_EQ(a.rows[i].index, b.rows[i].index);
        EXPECT_EQ(a.rows[i].status, b.rows[i].status);
        EXPECT_EQ(a.rows[i].error_kind, b.rows[i].error_kind);
        EXPECT_EQ(a.rows[i].error, b.rows[i].error);
        EXPECT_EQ(a.rows[i].values, b.rows[i].values);  // JSON numbers: equal bit for bit
    }
}

}  // namespace

TEST(SweepFilesReader, ALibraryReadDoesNotForkAndReadsWhatAChildReads) {
    static const bool registered = [] { return ::pthread_atfork(&count_fork, nullptr, nullptr) == 0; }();
    ASSERT_TRUE(registered);
    test::TempDir dir;
    const std::string path = write_small_sweep(dir);
    const int before = g_forks;
    const SweepFile here = read_sweep(path);
    const SweepFile in_process = read_sweep(path, TableIsolation::InProcess);
    EXPECT_EQ(g_forks, before) << "a library call reads a sweep file in this process";
    const SweepFile child = read_sweep(path, TableIsolation::Child);
    EXPECT_EQ(g_forks, before + 1);
    read_sweep(path, TableIsolation::Auto);  // no checksum block: in a child, as the CLI reads it
    EXPECT_EQ(g_forks, before + 2);
    ASSERT_EQ(here.rows.size(), 4u);
    EXPECT_EQ(here.rows[0].status, "failed");
    expect_same(here, child);
    expect_same(in_process, child);
}

TEST(SweepFilesReader, ADamagedFileSaysTheSameInProcessAndInAChild) {
    test::TempDir dir;
    const std::string path = write_small_sweep(dir);
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
    const BadInput here = test::expect_bad_input([&] { read_sweep(path, TableIsolation::InProcess); }, "sweep file");
    const BadInput child = test::expect_bad_input([&] { read_sweep(path, TableIsolation::Child); }, "sweep file");
    EXPECT_EQ(std::string(here.what()), std::string(child.what()));
    EXPECT_EQ(here.value(), "'" + path + "'");
    const BadInput missing =
        test::expect_bad_input([&] { read_sweep((dir.path / "none.h5").string(), TableIsolation::Default, "--resume"); }, "--resume");
    EXPECT_NE(std::string(missing.what()).find("does not exist or is not a regular file"), std::string::npos) << missing.what();
}

TEST(SweepFilesReader, MergeRefusalsAreBadInputsOfTheInputAtFault) {
    test::TempDir dir;
    SweepFile a = read_sweep(write_small_sweep(dir));
    a.path = "s1/sweep.h5";
    SweepFile b = a;
    b.path = "s2/sweep.h5";
    const BadInput twice = test::expect_bad_input([&] { merge_sweeps({a, b}); }, "merge input 2");
    EXPECT_EQ(twice.kind(), Error::Kind::BadInput);
    EXPECT_EQ(std::string(twice.what()), "case 0 is in both 's1/sweep.h5' and 's2/sweep.h5'");  // the text as before
    b.fingerprint = "0123456789abcdef";
    test::expect_bad_input([&] { merge_sweeps({a, b}); }, "merge input 2");
    test::expect_bad_input([&] { merge_sweeps({}); }, "merge inputs");
    SweepFile part = a;
    part.rows.resize(1);
    test::expect_bad_input([&] { merge_sweeps({part}); }, "merge inputs");
}
