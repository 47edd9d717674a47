#include "granflow/io/TableFile.hpp"

#include <fcntl.h>
#include <nettle/sha2.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>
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

// The SHA-256 of the bytes of `f` from `from` to its end, which must be at `size` (a file that
// grows or shrinks while read is refused).
std::string sha256_from(const Fd& f, const std::string& path, std::uint64_t from, std::uint64_t size) {
    sha256_ctx ctx;
    sha256_init(&ctx);
    std::vector<std::uint8_t> buf(1 << 16);
    std::uint64_t at = from;
    for (;;) {
        const ssize_t got = ::pread(f.fd, buf.data(), buf.size(), static_cast<off_t>(at));
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) throw BadTable(path, concat("cannot be read for its checksum (", std::strerror(errno), ")"));
        if (got == 0) break;
        at += static_cast<std::uint64_t>(got);
        if (at > size) break;  // growing while read: refused below
        sha256_update(&ctx, static_cast<std::size_t>(got), buf.data());
    }
    if (at != size)
        throw BadTable(path, concat("changed size while it was read for its checksum (", size, " bytes, then ", at, ")"));
    std::uint8_t md[SHA256_DIGEST_SIZE];
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, md);
    return hex(md, SHA256_DIGEST_SIZE);
}

constexpr std::string_view kBlockMagic = "granflow-table-checksum 1\n";
constexpr std::string_view kBlockDigest = "sha256 ";
constexpr std::string_view kHdf5Signature = "\x89HDF\r\n\x1a\n";

// `n` bytes at `offset`, or fewer at the end of the file.
std::string read_at(const Fd& f, const std::string& path, std::uint64_t offset, std::size_t n) {
    std::string out(n, '\0');
    std::size_t got = 0;
    while (got < n) {
        const ssize_t r = ::pread(f.fd, out.data() + got, n - got, static_cast<off_t>(offset + got));
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) throw BadTable(path, concat("cannot be read (", std::strerror(errno), ")"));
        if (r == 0) break;
        got += static_cast<std::size_t>(r);
    }
    out.resize(got);
    return out;
}

// The digest a checksum block holds, if `block` is one byte for byte (checksum_block's layout);
// empty otherwise.
std::string digest_of_block(const std::string& block) {
    const std::size_t at = kBlockMagic.size() + kBlockDigest.size(), end = at + 2 * SHA256_DIGEST_SIZE;
    if (block.size() != kChecksumBlockBytes || block.compare(0, kBlockMagic.size(), kBlockMagic) != 0 ||
        block.compare(kBlockMagic.size(), kBlockDigest.size(), kBlockDigest) != 0 || block[end] != '\n')
        return {};
    const std::string digest = block.substr(at, end - at);
    if (digest.find_first_not_of("0123456789abcdef") != std::string::npos) return {};
    if (block.find_first_not_of('\0', end + 1) != std::string::npos) return {};
    return digest;
}

}  // namespace

std::uint64_t check_table_file(const std::string& path) {
    Fd f;
    return open_checked(path, f, false);
}

std::string checksum_block(std::string_view rest) {
    sha256_ctx ctx;
    sha256_init(&ctx);
    sha256_update(&ctx, rest.size(), reinterpret_cast<const std::uint8_t*>(rest.data()));
    std::uint8_t md[SHA256_DIGEST_SIZE];
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, md);
    std::string block = concat(kBlockMagic, kBlockDigest, hex(md, SHA256_DIGEST_SIZE), "\n");
    block.resize(kChecksumBlockBytes, '\0');
    return block;
}

TableChecksum check_table_checksum(const std::string& path) {
    Fd f;
    const std::uint64_t size = open_checked(path, f, false);
    const std::string head = read_at(f, path, 0, kChecksumBlockBytes + kHdf5Signature.size());
    if (head.compare(0, kHdf5Signature.size(), kHdf5Signature) == 0) return {};  // no block
    const std::string digest = digest_of_block(head.substr(0, std::min(head.size(), kChecksumBlockBytes)));
    if (digest.empty())
        throw BadTable(path, concat("not an HDF5 file: it begins with neither the HDF5 signature nor granflow's "
                                    "checksum block (\"", kBlockMagic.substr(0, kBlockMagic.size() - 1),
                                    "\" and the SHA-256 of the rest, docs/table-format.md); wrong format, or a table "
                                    "whose first ", kChecksumBlockBytes, " bytes are damaged"));
    if (head.compare(kChecksumBlockBytes, kHdf5Signature.size(), kHdf5Signature) != 0)
        throw BadTable(path, concat("has granflow's checksum block but no HDF5 signature after it, at byte ",
                                    kChecksumBlockBytes, " (damaged or not a table)"));
    const std::string got = sha256_from(f, path, kChecksumBlockBytes, size);
    if (got == digest) return {TableChecksum::State::Verified, {}};
    return {TableChecksum::State::Mismatch,
            concat("its bytes after the checksum block have SHA-256 ", got, ", but the block says ", digest,
                   ": the file was damaged, or edited by a tool that does not recompute the block (h5py in 'a' mode, "
                   "say); refused before the HDF5 library read any of it. Restore it, or write it anew with tablegen")};
}

bool verify_table_checksum(const std::string& path) {
    const TableChecksum c = check_table_checksum(path);
    if (c.state == TableChecksum::State::Mismatch) throw BadTable(path, c.problem);
    return c.state == TableChecksum::State::Verified;
}

std::string table_sha256(const std::string& path) {
    Fd f;
    const std::uint64_t size = open_checked(path, f, true);  // an empty file has a checksum too
    return sha256_from(f, path, 0, size);
}

}  // namespace granflow
