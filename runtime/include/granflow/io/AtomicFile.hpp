#pragma once
// Write-then-rename: outputs appear whole or not at all. A temporary file beside the target
// is renamed over it on commit(); it is removed if the writer fails, throws, or is interrupted
// by SIGINT/SIGTERM (after install_signal_cleanup()).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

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

/// On SIGINT or SIGTERM, removes every uncommitted temporary file, then dies of the signal. A
/// signal ignored when it is called (SIG_IGN) stays ignored.
void install_signal_cleanup();
/// A child process that writes into a staging folder (0: none); the signal cleanup kills and
/// reaps it before it removes the staged files.
void set_cleanup_child(int pid);

/// Removes what a killed run (kill -9) left in `dir`: its temporaries and staging folders, when
/// the process that made them is gone; a file set aside during a commit is put back if its
/// replacement never arrived. AtomicFile and OutputSet call it before they write into a folder.
void remove_orphans(const std::string& dir);

}  // namespace granflow

namespace granflow {

/// One version of a file: its device, inode, size and modification time. A rename onto the path
/// (every commit) gives another inode, a write another size or time, so two equal versions read
/// at two moments mean no commit or write came between them, as far as the clock resolves.
struct FileVersion {
    bool exists = false;
    std::uint64_t device = 0, inode = 0;
    std::int64_t size = 0, mtime_ns = 0;
    bool operator==(const FileVersion& o) const {
        return exists == o.exists && (!exists || (device == o.device && inode == o.inode && size == o.size &&
                                                  mtime_ns == o.mtime_ns));
    }
};

/// `path`'s version now (stat, following links); exists = false when there is no such file
/// (ENOENT, ENOTDIR). Any other failure (a symlink loop, no permission) is an OutputError.
FileVersion version_of(const std::string& path);

/// All or nothing for a run's outputs: every file is written into a staging folder inside `dir`,
/// and commit() moves them all in together. A run that fails before commit(), or whose commit
/// fails, leaves `dir` exactly as it was: no new files, no changed files, no temporaries, and no
/// folder that the set created. Existing files are set aside (renamed) until the last rename
/// has succeeded, and put back if one fails. SIGINT/SIGTERM remove the staging folder (after
/// install_signal_cleanup()). Commits into one folder are serialised (an flock on the folder):
/// two runs into the same folder at once leave one whole set, never a mix of both.
class OutputSet {
public:
    explicit OutputSet(std::string dir);
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;
    ~OutputSet();

    const std::string& dir() const { return dir_; }
    /// Reserves `name` (a path relative to dir, subfolders allowed) and returns where to write it
    /// now, inside the staging folder. The staging folder (and dir) is created at the first call.
    std::string stage(const std::string& name);
    /// Writes `text` to the staged `name`; an OutputError if it cannot be written in full.
    void write_text(const std::string& name, const std::string& text);
    /// The staging folder, for a program that writes beside the staged files (the plots).
    const std::string& staging() const { return staging_; }
    /// The final paths, dir/name, in the order staged.
    std::vector<std::string> paths() const;
    /// Moves every staged file onto its final name, or none.
    void commit();
    /// As commit(), with two steps under the folder's lock, so that no other commit comes
    /// between them and the renames: `check` runs before any file moves, and refuses the commit
    /// by throwing (then nothing moves, the exception propagates and the set stays uncommitted:
    /// its destructor leaves the folder as it was); `after` runs once every file is in place
    /// (to record what was written, say with version_of()).
    void commit(const std::function<void()>& check, const std::function<void()>& after = {});

private:
    void prepare();
    void make_folders();
    void sync_staged() const;
    void move_staged();
    void discard() noexcept;
    std::string dir_, staging_;
    std::vector<std::string> names_;
    std::vector<std::string> created_dirs_;  ///< folders created outside staging, outermost first
    std::vector<std::string> staged_dirs_;   ///< staging and its subfolders, outermost first
    std::vector<int> file_slots_, dir_slots_;  ///< signal-cleanup registrations
    bool committed_ = false;
};

}  // namespace granflow
