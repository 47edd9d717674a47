#pragma once
// Write-then-rename: outputs appear whole or not at all. A temporary file beside the target
// is renamed over it on commit(); it is removed if the writer fails, throws, or is interrupted
// by SIGINT/SIGTERM (after install_signal_cleanup()).
#include <string>

namespace granflow {

class AtomicFile {
public:
    /// Creates an empty temporary file beside `target` (so an unwritable destination fails at
    /// once). The target's directory must exist.
    explicit AtomicFile(std::string target);
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    ~AtomicFile();

    const std::string& temp_path() const { return temp_; }
    const std::string& target() const { return target_; }
    /// Flushes the finished temporary file to disk and renames it onto the target.
    void commit();

private:
    std::string target_, temp_;
    int slot_ = -1;
    bool committed_ = false;
};

/// Writes `text` to `path` atomically.
void write_text_atomically(const std::string& path, const std::string& text);

/// On SIGINT or SIGTERM, removes every uncommitted temporary file, then dies of the signal.
void install_signal_cleanup();

}  // namespace granflow
