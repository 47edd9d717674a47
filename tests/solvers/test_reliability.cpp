// Untrusted inputs and failing disks (issue 12), through the granflow command as a user or a
// failing machine meets it. Independent truths: the folder's contents before the run, the
// system's own error text (strerror), a process that is known to be gone, the exit status.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../common/TestSupport.hpp"
#include "granflow/io/Hdf5File.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {

const std::string kChute = GRANFLOW_SOURCE_DIR "/scenes/paper-fig9.toml";
const std::string kShear = GRANFLOW_SOURCE_DIR "/scenes/simple-shear.toml";

test::CommandResult run_granflow(const std::string& args) { return test::run_command(std::string(GRANFLOW_EXE) + " " + args); }


// The id of a process that has exited and been reaped: no process has it now.
pid_t dead_pid() {
    const pid_t p = fork();
    if (p == 0) _exit(0);
    int st = 0;
    waitpid(p, &st, 0);
    return p;
}

// A small tmpfs, full but for `free_kib`; unmounted when it goes. Root and a kernel that allows
// mounts are needed: ok() says whether it could be made.
struct FullDisk {
    test::TempDir dir;
    bool mounted = false;
    explicit FullDisk(int size_kib, int free_kib) {
        mounted = ::mount("tmpfs", dir.path.c_str(), "tmpfs", 0, ("size=" + std::to_string(size_kib) + "k").c_str()) == 0;
        if (!mounted) return;
        std::ofstream f(dir.path / "filler", std::ios::binary);
        const std::string block(1024, 'x');
        for (int i = 0; i < size_kib - free_kib && f; ++i) f << block;
    }
    ~FullDisk() {
        if (mounted) ::umount(dir.path.c_str());
    }
    bool ok() const { return mounted; }
};

}  // namespace

TEST(Reliability, ClosuresRefuseStatesWithNoFiniteAnswer) {
    // One range for T, stated one way, whatever is wrong with it (Closures::kReportedTRange).
    const std::string base = "closures --scene " + kChute + " --nu 0.8 --T ";
    const std::string range = " is outside the allowed range (0, inf) m^2/s^2";
    for (auto [T, says] : {std::pair{"0", "--T[0] = 0" + range + "; at T = 0 (and -0) mu, zeta and k are infinite"},
                           {"-0", "--T[0] = -0" + range + "; at T = 0 (and -0)"},
                           {"nan", "--T[0] = nan" + range},
                           {"-1", "--T[0] = -1" + range},
                           {"inf", "--T[0] = inf" + range},
                           {"1e308", "--T[0] = 1e+308" + range + "; at nu = 0.8 the closure a = inf overflows a double"},
                           {"1e-400", "--T[0] = '1e-400' underflows a double (magnitude 0 or at least 2.2e-308)"}}) {
        const auto r = run_granflow(base + T);
        EXPECT_EQ(r.status, 2) << T << "\n" << r.out;
        EXPECT_NE(r.out.find(says), std::string::npos) << T << "\n" << r.out;
        EXPECT_EQ(r.out.find("[0, inf)"), std::string::npos) << T << "\n" << r.out;
        EXPECT_EQ(r.out.find("null"), std::string::npos) << T;
    }
    // One T for two nu: the entry the user typed, --T[0], wherever the state fails.
    const auto r = run_granflow("closures --scene " + kChute + " --nu 0.8,0.85 --T 1e308");
    EXPECT_NE(r.out.find("--T[0] = 1e+308" + range + "; at nu = 0.8 "), std::string::npos) << r.out;
}

TEST(Reliability, NumbersBeyondTheirTypeAreOutOfRangeNotWords) {
    // toml++ refuses an integer beyond 64 bits; it is a number, out of the key's range.
    test::TempDir t;
    const std::string out = " --no-plot --out " + (t.path / "out").string();
    auto r = run_granflow("chute --scene " + kChute + " --set chute.half_width_d=99999999999999999999" + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("--set chute.half_width_d=99999999999999999999: chute.half_width_d = 1e+20 is outside the "
                         "allowed range (0, 1e5]"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find("is not a number"), std::string::npos) << r.out;
    r = run_granflow("chute --scene " + kChute + " --set chute.g=-1e999" + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("chute.g = -1e999 overflows a double; allowed: a number a double can hold"), std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(t.path / "out"));
}

TEST(Reliability, DevicesFoldersAndEmptyFilesAreNoScenes) {
    // Every read error is an error (EIO from /proc/self/mem is not an empty scene), nothing that is
    // not a regular file is read (a FIFO must not hang), and an empty file is not the defaults.
    test::TempDir t;
    const fs::path fifo = t.path / "fifo", folder = t.path / "folder", empty = t.path / "empty.toml",
                   blank = t.path / "blank.toml", out = t.path / "out";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
    fs::create_directory(folder);
    std::ofstream(empty).close();
    std::ofstream(blank) << " \n\t\n";
    fs::create_directory(out);
    std::ofstream(out / "kept.txt") << "a file of an earlier run";
    const auto before = test::snapshot(t.path);
    const std::string eio = std::string("cannot be read (") + std::strerror(EIO) + ")";
    const std::string not_regular = "is not a regular file";
    const std::vector<std::pair<std::string, std::string>> scenes = {
        {"/proc/self/mem", eio},     {"/dev/zero", not_regular},   {"/dev/urandom", not_regular},
        {"/dev/null", not_regular},  {fifo.string(), not_regular}, {folder.string(), "is a folder"},
        {empty.string(), "is empty (zero bytes); to run every key at its default on purpose, give a scene with a "
                         "comment only"},
        {blank.string(), "holds only white space"}};
    for (const std::string cmd : {"chute --no-plot", "shear --no-plot", "sweep --vary chute.half_width_d=5,6"}) {
        for (const auto& [scene, says] : scenes) {
            // timeout: a scene whose read blocks (a FIFO) fails the test instead of hanging it
            const auto r = test::run_command("timeout 20 " GRANFLOW_EXE " " + cmd + " --scene '" + scene + "' --out " +
                                             out.string());
            EXPECT_EQ(r.status, 2) << cmd << " " << scene << "\n" << r.out;
            EXPECT_NE(r.out.find("granflow: error: --scene = '" + scene + "' " + says), std::string::npos)
                << cmd << " " << scene << "\n" << r.out;
        }
    }
    EXPECT_EQ(test::snapshot(t.path), before);  // --out as it was, and no scene touched
}

TEST(Reliability, ASweepTableThatIsNoFileIsABadInputOfItsKey) {
    // docs/sweeps.md: a bad input found before any case runs is exit 2 and writes nothing.
    test::TempDir t;
    const fs::path out = t.path / "out";
    for (auto [table, says] : {std::pair{std::string("/dev/zero"),
                                         "is not a regular file (a device, a FIFO or a socket)"},
                               {t.path.string(), "is a folder"},
                               {(t.path / "missing.h5").string(), "does not exist"}}) {
        const auto r = run_granflow("sweep --scene " + kChute + " --vary 'model.table=\"" + table + "\"' --out " +
                                    out.string());
        EXPECT_EQ(r.status, 2) << table << "\n" << r.out;
        EXPECT_NE(r.out.find("--vary model.table=\"" + table + "\": model.table = '" + table + "' " + says +
                             "; allowed: a coefficient table file"),
                  std::string::npos)
            << r.out;
    }
    EXPECT_FALSE(fs::exists(out));
}

TEST(Reliability, OneTomlValuePerSetAndNoSilentUnderflow) {
    test::TempDir t;
    const std::string out = " --no-plot --out " + t.path.string();
    auto r = run_granflow("shear --scene " + kShear + " --set \"$(printf 'shear.nu=0.8\\nmaterial.d = 1')\"" + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("granflow: error: shear.nu = "), std::string::npos) << r.out;  // the key named
    r = run_granflow("shear --scene " + kShear + " --set 'material.a0=1e-400'" + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("material.a0 = 1e-400 underflows a double"), std::string::npos) << r.out;
    std::ofstream(t.path / "u.toml") << "[material]\na0 = 3e-330\n";
    r = run_granflow("shear --scene " + (t.path / "u.toml").string() + out);
    EXPECT_NE(r.out.find("scene '" + (t.path / "u.toml").string() + "': material.a0 = 3e-330 underflows"),
              std::string::npos)
        << r.out;
    r = run_granflow("coefficients --phi 1e-400");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_FALSE(fs::exists(t.path / "summary.json"));
}

TEST(Reliability, AFullDiskNamesTheFileAndTheReasonAndLeavesNothing) {
    FullDisk disk(256, 8);  // room for the folder, not for the outputs
    if (!disk.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
    const auto before = test::snapshot(disk.dir.path);
    for (const std::string& cmd : {"chute --scene " + kChute, "shear --scene " + kShear}) {
        const auto out = disk.dir.path / "out";
        const auto r = run_granflow(cmd + " --no-plot --out " + out.string());
        EXPECT_EQ(r.status, 1) << cmd << "\n" << r.out;  // an error, not a signal (139 would be SIGSEGV)
        EXPECT_NE(r.out.find("granflow: error: cannot write '" + out.string() + "/"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(std::strerror(ENOSPC)), std::string::npos) << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line, no HDF5 stack:\n" << r.out;
        EXPECT_EQ(test::snapshot(disk.dir.path), before) << cmd;
    }
}

TEST(Reliability, ALaterRunRemovesWhatAKilledRunLeft) {
    test::TempDir t;
    const std::string dead = std::to_string(dead_pid()), alive = std::to_string(getpid());
    // A staging folder and temporaries of a process that is gone, one of a live process, and a
    // summary.json set aside by a commit that was killed before the new one arrived.
    fs::create_directories(t.path / (".granflow-staging." + dead + ".0") / "runs");
    std::ofstream(t.path / (".granflow-staging." + dead + ".0") / "profile.csv") << "half";
    std::ofstream(t.path / (".result.h5.tmp." + dead + ".3")) << "half";
    std::ofstream(t.path / (".result.h5.tmp." + alive + ".3")) << "in use";
    std::ofstream(t.path / (".notes.granflow-old." + dead)) << "my notes";
    std::ofstream(t.path / ".hidden.tmp.txt") << "a user's file";
    const auto r = run_granflow("chute --no-plot --scene " + kChute + " --out " + t.path.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_FALSE(fs::exists(t.path / (".granflow-staging." + dead + ".0")));
    EXPECT_FALSE(fs::exists(t.path / (".result.h5.tmp." + dead + ".3")));
    EXPECT_TRUE(fs::exists(t.path / (".result.h5.tmp." + alive + ".3")));  // its process still runs
    EXPECT_EQ(test::snapshot(t.path)["notes"], "my notes");                         // put back
    EXPECT_TRUE(fs::exists(t.path / ".hidden.tmp.txt"));
    for (const auto& e : fs::directory_iterator(t.path))
        EXPECT_EQ(e.path().filename().string().find("granflow-staging"), std::string::npos) << e.path();
}

TEST(Reliability, AnInterruptedRunLeavesAllOrNothing) {
    // SIGTERM at several moments of a shear run with two large sweeps and its plots: each time the
    // folder holds either nothing new or the whole set, never a part.
    const std::string args = "shear --scene " + kShear +
                             " --set 'shear.sweep_nu=[0.76,0.89,4000]' --set 'shear.sweep_shear_rate=[1e-3,1e4,4000]'";
    int complete = 0, untouched = 0;
    for (double delay : {0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6}) {
        test::TempDir t;
        const auto out = t.path / "out";
        const auto r = test::run_command("timeout -s TERM " + std::to_string(delay) + " " + GRANFLOW_EXE + " " + args +
                                         " --out " + out.string());
        const auto files = test::snapshot(out);
        if (files.empty()) {
            ++untouched;
            EXPECT_FALSE(fs::exists(out)) << "the folder the run created is removed too (" << delay << " s)";
        } else {
            ++complete;
            EXPECT_EQ(r.status, 0) << delay << " s\n" << r.out;
            EXPECT_EQ(files.size(), 7u) << delay << " s";  // 5 data files and 2 PNGs
        }
        for (const auto& [name, text] : files) EXPECT_NE(name[0], '.') << name << " left at " << delay << " s";
    }
    EXPECT_GT(untouched, 0);  // the early signals did interrupt
}

TEST(Reliability, TwoRunsIntoOneFolderLeaveOneWholeSet) {
    test::TempDir t;
    for (int trial = 0; trial < 6; ++trial) {
        const std::string base = std::string(GRANFLOW_EXE) + " chute --no-plot --scene " + kChute + " --out " + t.path.string();
        std::thread a([&] { test::run_command(base + " --set chute.half_width_d=10"); });
        std::thread b([&] { test::run_command(base + " --set chute.half_width_d=12"); });
        a.join();
        b.join();
        // Which run won does not matter; that every file comes from the same run does.
        std::ifstream js(t.path / "summary.json");
        const auto j = nlohmann::json::parse(js);
        const double b_d = j["half_width_d"];
        const Hdf5File h = Hdf5File::open_read((t.path / "result.h5").string());
        EXPECT_EQ(h.attribute_double("record.inputs.chute.half_width_d"), b_d) << trial;
        EXPECT_NEAR(h.read_double("eta_over_d").back(), b_d, 1e-9) << trial;
        std::ifstream csv(t.path / "profile.csv");
        std::string line, last;
        while (std::getline(csv, line)) last = line;
        EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), b_d, 1e-9) << trial;
    }
}

TEST(Reliability, TablegenRemovesTheTemporaryAKilledRunLeft) {
    // `tablegen table` killed with -9 leaves .NAME.tmp.PID.N; the next run to that folder removes
    // it once its process is gone.
    test::TempDir t;
    const auto orphan = t.path / (".one.h5.tmp." + std::to_string(dead_pid()) + ".0");
    std::ofstream(orphan) << "half a table";
    const auto r = test::run_command(std::string(GRANFLOW_TABLEGEN_EXE) + " table --phi 20,21,22,23,24,25,26,27 --mc-samples 1000 -o " +
                                     (t.path / "one.h5").string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_FALSE(fs::exists(orphan));
    EXPECT_TRUE(fs::exists(t.path / "one.h5"));
}
