// Write-then-rename: the target appears only on commit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
