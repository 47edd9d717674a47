#include "granflow/AtomicFile.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "granflow/Error.hpp"

namespace granflow {

namespace {

// Fixed storage that a signal handler may read: unlink() is async-signal-safe.
constexpr int kSlots = 32;
constexpr std::size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];
std::atomic<unsigned> g_counter{0};

extern "C" void on_signal(int sig) {
    for (int i = 0; i < kSlots; ++i)
        if (g_used[i].load()) ::unlink(g_paths[i]);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

}  // namespace

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
    namespace fs = std::filesystem;
    const fs::path t(target_);
    const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw make_error("output '", target_, "': directory '", dir.string(), "' does not exist");
    if (fs::is_directory(t)) throw make_error("output '", target_, "' is a directory; a file path is required");
    temp_ = (dir / ("." + t.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                    std::to_string(g_counter.fetch_add(1))))
                .string();
    if (temp_.size() + 1 > kPathMax) throw make_error("output '", target_, "': path is too long");
    // Create the temporary now: an unwritable destination fails before any work is done.
    const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) throw make_error("output '", target_, "': cannot create '", temp_, "': ", std::strerror(errno));
    ::close(fd);
    for (int i = 0; i < kSlots; ++i) {
        bool expected = false;
        if (g_used[i].compare_exchange_strong(expected, true)) {
            std::memcpy(g_paths[i], temp_.c_str(), temp_.size() + 1);
            slot_ = i;
            break;
        }
    }
}

AtomicFile::~AtomicFile() {
    if (!committed_) std::remove(temp_.c_str());
    if (slot_ >= 0) g_used[slot_].store(false);
}

void AtomicFile::commit() {
    // Data on disk before the name: a crash after the rename never shows a short file.
    const int fd = ::open(temp_.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw make_error("output '", target_, "': cannot flush '", temp_, "': ", std::strerror(err));
    }
    ::close(fd);
    if (std::rename(temp_.c_str(), target_.c_str()) != 0)
        throw make_error("output '", target_, "': cannot rename '", temp_, "' onto it: ", std::strerror(errno));
    committed_ = true;
}

void write_text_atomically(const std::string& path, const std::string& text) {
    AtomicFile f(path);
    {
        std::ofstream o(f.temp_path());
        o << text;
        o.close();
        if (!o) throw make_error("output '", path, "': write failed");
    }
    f.commit();
}

void install_signal_cleanup() {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
}

}  // namespace granflow
