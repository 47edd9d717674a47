// Write-then-rename: the target appears only on commit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "../common/TestSupport.hpp"
#include "granflow/AtomicFile.hpp"
#include "granflow/Error.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir() {
    char tmpl[] = "/tmp/granflow-atomic-XXXXXX";
    return mkdtemp(tmpl);
}
std::size_t entries(const fs::path& d) { return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), {})); }
}  // namespace

TEST(AtomicFile, CommitRenamesOntoTheTarget) {
    const auto d = temp_dir();
    const auto target = (d / "out.txt").string();
    {
        AtomicFile f(target);
        std::ofstream(f.temp_path()) << "whole";
        EXPECT_FALSE(fs::exists(target));
        f.commit();
    }
    EXPECT_TRUE(fs::exists(target));
    EXPECT_EQ(entries(d), 1u);
    fs::remove_all(d);
}

TEST(AtomicFile, AbandonedWriteLeavesNothing) {
    const auto d = temp_dir();
    {
        AtomicFile f((d / "out.txt").string());
        std::ofstream(f.temp_path()) << "half";
    }
    EXPECT_EQ(entries(d), 0u);
    fs::remove_all(d);
}

TEST(AtomicFile, RefusesMissingDirectoryAndDirectoryTargets) {
    EXPECT_THROW(AtomicFile("/nonexistent-granflow/x.h5"), Error);
    EXPECT_THROW(AtomicFile("/tmp"), Error);
}

// OutputSet: all of a run's files or none.

TEST(OutputSet, CommitMovesEveryFileInTogether) {
    const auto d = temp_dir();
    std::ofstream(d / "summary.json") << "old";
    {
        OutputSet out(d.string());
        out.write_text("summary.json", "new");
        out.write_text("runs/fig09/profile.csv", "x,y\n");
        EXPECT_EQ(test::snapshot(d).count("runs"), 0u);  // nothing final before commit
        EXPECT_EQ(test::snapshot(d)["summary.json"], "old");
        out.commit();
        EXPECT_EQ(out.paths().size(), 2u);
    }
    const auto after = test::snapshot(d);
    EXPECT_EQ(after.at("summary.json"), "new");
    EXPECT_EQ(after.at("runs/fig09/profile.csv"), "x,y\n");
    EXPECT_EQ(after.size(), 4u) << "no temporaries or staging left";  // summary.json, runs, runs/fig09, profile.csv
    fs::remove_all(d);
}

TEST(OutputSet, AFailedRunLeavesTheFolderExactlyAsItWas) {
    const auto d = temp_dir();
    std::ofstream(d / "keep.txt") << "mine";
    std::ofstream(d / "profile.csv") << "old profile";
    const auto before = test::snapshot(d);
    {
        OutputSet out((d / "a" / "b").string());  // folders that do not exist yet
        out.write_text("profile.csv", "new");
    }  // no commit: the run failed
    EXPECT_EQ(test::snapshot(d), before);
    {
        OutputSet out(d.string());
        out.write_text("profile.csv", "new");
        out.stage("chute-profiles.png");  // reserved for a plot that never ran
        EXPECT_THROW(out.commit(), OutputError);
    }
    EXPECT_EQ(test::snapshot(d), before);
    fs::remove_all(d);
}

TEST(OutputSet, ACommitThatFailsHalfwayPutsEveryFileBack) {
    const auto d = temp_dir();
    std::ofstream(d / "a.csv") << "old a";
    fs::create_directory(d / "c.csv");  // a folder where the last file must go: its rename fails
    const auto before = test::snapshot(d);
    {
        OutputSet out(d.string());
        out.write_text("a.csv", "new a");
        out.write_text("b.csv", "new b");
        out.write_text("c.csv", "new c");
        EXPECT_THROW(out.commit(), OutputError);
    }
    EXPECT_EQ(test::snapshot(d), before);
    fs::remove_all(d);
}

TEST(OutputSet, RefusesNamesOutsideTheFolderAndAnEmptyPath) {
    EXPECT_THROW(OutputSet(""), BadInput);
    const auto d = temp_dir();
    OutputSet out(d.string());
    EXPECT_THROW(out.stage("../escape.txt"), OutputError);
    EXPECT_THROW(out.stage("/etc/passwd"), OutputError);
    fs::remove_all(d);
}
