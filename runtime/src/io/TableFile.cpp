#include "granflow/io/TableFile.hpp"

#include <fcntl.h>
#include <nettle/sha2.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "granflow/base/Error.hpp"

namespace granflow {

namespace {

const char* kind_of(mode_t m) {
    if (S_ISDIR(m)) return "is a folder";
    if (S_ISCHR(m)) return "is a character device";
    if (S_ISBLK(m)) return "is a block device";
    if (S_ISFIFO(m)) return "is a FIFO (named pipe)";
    if (S_ISSOCK(m)) return "is a socket";
    return "is not a regular file";
}

// An open descriptor, closed when it goes.
struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

// What a path that names no table file at all is: a bad input, named as the table.
[[noreturn]] void not_a_table(const std::string& path, const std::string& problem) {
    throw BadInput("table", "'" + path + "'", "a regular, non-empty HDF5 file of at most 1 GiB written by tablegen "
                   "(docs/table-format.md)", {}, problem);
}

// Opens `path` for reading without blocking (a FIFO with no writer would wait for one) and checks
// what the descriptor is: the file that is read is the file that was checked.
std::uint64_t open_checked(const std::string& path, Fd& f, bool empty_allowed) {
    if (path.empty()) not_a_table(path, "is an empty path");
    f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (f.fd < 0) {
        const int e = errno;
        not_a_table(path, e == ENOENT ? std::string("does not exist") : concat("cannot be opened (", std::strerror(e), ")"));
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) not_a_table(path, concat("cannot be examined (", std::strerror(errno), ")"));
    if (!S_ISREG(st.st_mode)) not_a_table(path, kind_of(st.st_mode));
    const auto size = static_cast<std::uint64_t>(st.st_size);
    if (size == 0 && !empty_allowed) not_a_table(path, "is empty (0 bytes; files of /proc and /sys say so too)");
    if (size > kMaxTableBytes) not_a_table(path, concat("is ", size, " bytes"));
    return size;
}

std::string hex(const std::uint8_t* md, std::size_t n) {
    std::string out;
    char two[3];
    for (std::size_t i = 0; i < n; ++i) std::snprintf(two, sizeof two, "%02x", md[i]), out += two;
    return out;
}

}  // namespace

std::uint64_t check_table_file(const std::string& path) {
    Fd f;
    return open_checked(path, f, false);
}

std::string table_sha256(const std::string& path) {
    Fd f;
    const std::uint64_t size = open_checked(path, f, true);  // an empty file has a checksum too
    sha256_ctx ctx;
    sha256_init(&ctx);
    std::vector<std::uint8_t> buf(1 << 16);
    std::uint64_t total = 0;
    for (;;) {
        const ssize_t got = ::read(f.fd, buf.data(), buf.size());
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) throw BadTable(path, concat("cannot be read for its checksum (", std::strerror(errno), ")"));
        if (got == 0) break;
        total += static_cast<std::uint64_t>(got);
        if (total > size) break;  // growing while read: refused below
        sha256_update(&ctx, static_cast<std::size_t>(got), buf.data());
    }
    if (total != size)
        throw BadTable(path, concat("changed size while it was read for its checksum (", size, " bytes, then ", total, ")"));
    std::uint8_t md[SHA256_DIGEST_SIZE];
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, md);
    return hex(md, SHA256_DIGEST_SIZE);
}

}  // namespace granflow
