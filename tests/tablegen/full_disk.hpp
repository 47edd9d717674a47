#pragma once
// A disk that is full, two honest ways, for the tests of what a write does then:
//   - a 64 KiB tmpfs mounted on a fresh folder and filled (root and a kernel that allows the
//     mount): writes fail with ENOSPC, "No space left on device";
//   - RLIMIT_FSIZE in the process that writes, with SIGXFSZ ignored: a write past the limit
//     fails with EFBIG, "File too large". Any process can do this.
// run_full() runs a body in a child process on the full disk and gives its exit status and what it
// said (through a pipe), so that the child's exit (HDF5's atexit cleanup included) is tested too.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../common/TestSupport.hpp"

namespace granflow::test {

enum class FullHow { Tmpfs, FileSizeLimit };

struct FullDisk {
    FullHow how;
    TempDir dir;
    bool mounted = false;
    std::string why_not;  // why the mount failed

    explicit FullDisk(FullHow h) : how(h) {
        if (how != FullHow::Tmpfs) return;
        mounted = ::mount("tmpfs", dir.path.c_str(), "tmpfs", 0, "size=64k") == 0;
        if (!mounted) {
            why_not = std::strerror(errno);
            return;
        }
        std::ofstream fill(dir.path / "filler", std::ios::binary);
        const std::string block(4096, 'x');
        for (int i = 0; i < 64 && fill; ++i) fill << block;  // until the disk refuses
    }
    ~FullDisk() {
        if (mounted) ::umount(dir.path.c_str());
    }
    FullDisk(const FullDisk&) = delete;
    FullDisk& operator=(const FullDisk&) = delete;

    bool ok() const { return how == FullHow::FileSizeLimit || mounted; }
    /// The system's text for a write that does not fit.
    std::string reason() const { return std::strerror(how == FullHow::Tmpfs ? ENOSPC : EFBIG); }
    const char* name() const { return how == FullHow::Tmpfs ? "64 KiB tmpfs" : "RLIMIT_FSIZE = 64 KiB"; }

    /// In a child process, after making this process's disk full (the limit, for FileSizeLimit):
    /// `body` returns what it has to say; the child then exits by exit(0), running every atexit
    /// handler. Returns (wait status, what it said).
    std::pair<int, std::string> run_full(const std::function<std::string()>& body) const {
        int fds[2];
        if (::pipe(fds) != 0) return {-1, "pipe failed"};
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::close(fds[0]);
            if (how == FullHow::FileSizeLimit) limit_file_size();
            const std::string said = body();
            (void)!::write(fds[1], said.data(), said.size());
            ::close(fds[1]);
            std::exit(0);
        }
        ::close(fds[1]);
        std::string said;
        char buf[4096];
        for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) said.append(buf, static_cast<std::size_t>(n));
        ::close(fds[0]);
        int status = 0;
        ::waitpid(pid, &status, 0);
        return {status, said};
    }

    /// The limit for this process and what it starts (it survives exec, as SIG_IGN does).
    static void limit_file_size() {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit r{64 * 1024, 64 * 1024};
        ::setrlimit(RLIMIT_FSIZE, &r);
    }
};

/// Runs check(disk) on each kind of full disk this machine can make; returns how many it could
/// (0: the test should skip).
inline int for_each_full_disk(const std::function<void(const FullDisk&)>& check) {
    int tried = 0;
    for (const auto how : {FullHow::Tmpfs, FullHow::FileSizeLimit}) {
        const FullDisk disk(how);
        if (!disk.ok()) continue;
        ++tried;
        check(disk);
    }
    return tried;
}

/// A failed write left nothing beside the filler the disk was filled with.
inline void expect_only_filler(const FullDisk& disk) {
    for (const auto& e : std::filesystem::directory_iterator(disk.dir.path))
        EXPECT_EQ(e.path().filename(), "filler") << disk.name() << ": left " << e.path();
}

/// "exited with status 0" or "killed by signal 11 (Segmentation fault)".
inline std::string describe_status(int status) {
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status))
        return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    return "status " + std::to_string(status);
}

}  // namespace granflow::test
