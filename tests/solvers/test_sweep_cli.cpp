// `granflow sweep` and `granflow merge` as a user runs them: a bad --vary writes nothing, Ctrl-C
// leaves a valid file of the finished cases that --resume completes, and shards merge into the
// file one process writes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "../common/TestSupport.hpp"
#include "granflow/solvers/SweepFiles.hpp"

using namespace granflow;

namespace {

const std::string kScene = std::string(GRANFLOW_SOURCE_DIR) + "/scenes/paper-fig9.toml";

test::CommandResult run_granflow(const std::string& args) {
    return test::run_command(std::string(GRANFLOW_EXE) + " " + args + " 2>&1");
}

std::string text_of(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST(SweepCli, BadInputWritesNothingAndExitsTwo) {
    test::TempDir dir;
    std::ofstream(dir.path / "keep.txt") << "mine";
    const auto before = test::snapshot(dir.path);
    const std::string out = " --out " + dir.path.string();
    for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
             {"--vary chute.nu_wall=0.86,1.5", "chute.nu_wall = 1.5 is outside the allowed range (0, 1)"},
             {"--vary chute.nu_wal=0.86", "unknown key 'chute.nu_wal'"},
             {"--vary chute.nu_wall=0.8:0.9:0", "count must be an integer in [1, 1e6]"},
             {"--vary chute.nu_wall=0.86 --shard 3/2", "--shard = '3/2'"},
             {"--vary chute.nu_wall=0.86 --threads -1", "--threads = -1"}}) {
        const auto r = run_granflow("sweep --scene " + kScene + " " + args + out);
        EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
        EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
    }
    EXPECT_EQ(test::snapshot(dir.path), before);
}

namespace {

// Starts `command` in a process group of its own, sends `sig` to the whole group after `ms`, as
// a terminal's Ctrl-C does; returns the exit status (-1: it finished first, or died of a signal).
int signalled(const std::string& command, int sig, int ms) {
    const pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0);
        execl("/bin/sh", "sh", "-c", ("exec " + command + " >/dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    setpgid(pid, pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    kill(-pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) && WEXITSTATUS(status) != 0 ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(SweepCli, CtrlCLeavesTheFinishedCasesAndResumeCompletesThem) {
    test::TempDir dir;
    const std::string args = std::string(GRANFLOW_EXE) + " sweep --scene " + kScene +
                             " --set chute.rel_tol=1e-11 --vary chute.half_width_d=500:2000:600 --out " +
                             dir.path.string();
    const int rc = signalled(args + " --threads 1", SIGINT, 400);
    if (rc == -1) GTEST_SKIP() << "the sweep finished within 0.4 s: nothing to interrupt";
    EXPECT_EQ(rc, 130);
    const auto part = solvers::read_sweep((dir.path / "sweep.h5").string());
    EXPECT_FALSE(part.complete);
    EXPECT_LT(part.rows.size(), 600u);
    for (std::size_t i = 0; i < part.rows.size(); ++i) EXPECT_EQ(part.rows[i].status, "ok");
    const std::string csv_part = text_of(dir.path / "sweep.csv");
    const auto again = test::run_command(args + " --threads 2 2>&1");  // neither --resume nor --overwrite: refused
    EXPECT_EQ(again.status, 2);
    EXPECT_NE(again.out.find("holds a sweep.h5 already"), std::string::npos) << again.out;
    const auto r = test::run_command(args + " --threads 2 --resume 2>&1");  // the threads do not change the rows
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find(std::to_string(part.rows.size()) + " kept"), std::string::npos) << r.out;
    const auto whole = solvers::read_sweep((dir.path / "sweep.h5").string());
    EXPECT_TRUE(whole.complete);
    ASSERT_EQ(whole.rows.size(), 600u);
    for (std::size_t i = 0; i < part.rows.size(); ++i) EXPECT_EQ(whole.rows[i].values, part.rows[i].values);
    // The kept rows are the first lines of the finished CSV, unchanged.
    EXPECT_EQ(text_of(dir.path / "sweep.csv").substr(0, csv_part.size()), csv_part);
}

// A batch system's time limit (SIGTERM) stops a sweep as Ctrl-C does, with 128 + 15.
TEST(SweepCli, SigtermStopsASweepWithItsFinishedCases) {
    test::TempDir dir;
    const int rc = signalled(std::string(GRANFLOW_EXE) + " sweep --scene " + kScene +
                                 " --set chute.rel_tol=1e-11 --vary chute.half_width_d=500:2000:1500 --threads 2 --out " +
                                 dir.path.string(),
                             SIGTERM, 500);
    if (rc == -1) GTEST_SKIP() << "the sweep finished within 0.5 s";
    EXPECT_EQ(rc, 143);
    EXPECT_FALSE(solvers::read_sweep((dir.path / "sweep.h5").string()).complete);
}

TEST(SweepCli, ShardsMergeIntoWhatOneProcessWrites) {
    test::TempDir dir;
    const std::string base = "sweep --scene " + kScene + " --vary chute.half_width_d=5:30:6 --vary chute.nu_wall=0.855,0.86";
    ASSERT_EQ(run_granflow(base + " --out " + (dir.path / "all").string()).status, 0);
    std::string shards;
    for (int k = 1; k <= 3; ++k) {
        const auto d = (dir.path / ("s" + std::to_string(k))).string();
        ASSERT_EQ(run_granflow(base + " --shard " + std::to_string(k) + "/3 --out " + d).status, 0);
        shards += " " + d;
    }
    const auto m = run_granflow("merge" + shards + " --out " + (dir.path / "merged").string());
    ASSERT_EQ(m.status, 0) << m.out;
    EXPECT_EQ(text_of(dir.path / "merged/sweep.csv"), text_of(dir.path / "all/sweep.csv"));
    const auto other = run_granflow(base + " --shard 1/3 --resume --out " + (dir.path / "s2").string());
    EXPECT_EQ(other.status, 2);
    EXPECT_NE(other.out.find("--shard = '1/3'"), std::string::npos) << other.out;
    const auto missing = run_granflow("merge " + (dir.path / "s1").string() + " --out " + (dir.path / "bad").string());
    EXPECT_EQ(missing.status, 2);
    EXPECT_NE(missing.out.find("8 of 12 cases are in none of the folders"), std::string::npos) << missing.out;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "bad"));
}

// A SIGINT the caller ignores (a script's background job) does not stop the sweep.
TEST(SweepCli, AnIgnoredSigintIsIgnored) {
    test::TempDir dir;
    const int rc = signalled("sh -c \"trap '' INT; exec " + std::string(GRANFLOW_EXE) + " sweep --scene " + kScene +
                                 " --vary chute.half_width_d=5:200:300 --threads 1 --out " + dir.path.string() + "\"",
                             SIGINT, 150);
    EXPECT_EQ(rc, -1);  // ran to its end: exit 0
    EXPECT_TRUE(solvers::read_sweep((dir.path / "sweep.h5").string()).complete);
}
