#pragma once
// A table file's bytes, and its checksum block put on and taken off by hand, as
// docs/table-format.md states the format (not by granflow's code): for the tests of tampered
// tables with and without the block.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "../common/TestSupport.hpp"

namespace granflow::test {

inline std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// coreutils' sha256sum of the bytes of `path` after the first `skip`.
inline std::string sha256sum_after(const std::string& path, std::size_t skip) {
    const auto r = run_command("tail -c +" + std::to_string(skip + 1) + " '" + path + "' | sha256sum");
    EXPECT_EQ(r.status, 0) << r.out;
    return r.out.substr(0, 64);
}

inline std::uint64_t u64_at(const std::string& b, std::size_t at) {
    std::uint64_t v;
    std::memcpy(&v, b.data() + at, 8);
    return v;
}
inline void put_u64(std::string& b, std::size_t at, std::uint64_t v) { std::memcpy(b.data() + at, &v, 8); }

/// The file without its 512-byte user block: the HDF5 part, with the version-0 superblock's base
/// address back at 0 and its end-of-file address 512 less.
inline std::string without_block(const std::string& with) {
    std::string b = with.substr(512);
    EXPECT_EQ(b.compare(0, 8, "\x89HDF\r\n\x1a\n"), 0);
    EXPECT_EQ(u64_at(b, 24), 512u);
    put_u64(b, 24, 0);
    put_u64(b, 40, u64_at(b, 40) - 512);
    return b;
}

/// The inverse: a block holding the SHA-256 of the rest (sha256sum's), as tablegen writes it.
/// `scratch` is a file it may overwrite.
inline std::string with_block(const std::string& without, const std::string& scratch) {
    std::string b = without;
    put_u64(b, 24, 512);
    put_u64(b, 40, u64_at(b, 40) + 512);
    write_bytes(scratch, b);
    std::string block = "granflow-table-checksum 1\nsha256 " + sha256sum_after(scratch, 0) + "\n";
    block.resize(512, '\0');
    return block + b;
}

}  // namespace granflow::test
