// libFuzzer target: the table loaders, granflow::CoefficientTable::load(path) and
// FullAverageTable::load(path) (issue 24: its leave-one-out and bound checks), on any bytes
// written to a temporary file (one per process, rewritten for every input). A table that loads is
// then interpolated at both ends of its grid and in the middle (with its error estimate; a
// full-average table in 2-D and inverted).
// A granflow::Error (BadTable above all) is the expected answer to a bad file; anything else
// escaping, a crash, a hang (-timeout), a leak or a sanitizer report is a finding; HDF5 itself is
// Debian's library (not instrumented), so a crash inside it is a finding against HDF5.
// Seeds: generated at build time by tests/fuzz/make-table-seeds from tables/savage1998.h5.
// Built by scripts/fuzz (clang++-14, ASan + UBSan, GRANFLOW_BUILD_FUZZ=ON).
//
// The loaders read in this process (the libraries' default, TableReader.hpp), so the fuzzer's
// coverage and the sanitizers see every read. Two paths are fuzzed: inputs that begin with a
// checksum block (the sealed-* seeds, and shipped.h5) go through verify_table_checksum, where any
// mutation outside the block, and any inside it, is refused before libhdf5 sees a byte; inputs
// that begin with the HDF5 signature (the other seeds) have no block and go to libhdf5 as they
// are, as before: its crashes on them are the known third-party findings (tests/fuzz/findings/),
// which the command-line tools avoid by reading such a file in a child (--table-reader auto).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "granflow/tables/CoefficientTable.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/tables/FullAverageTable.hpp"

namespace {

std::string g_path;

void remove_file() {
    if (!g_path.empty()) std::remove(g_path.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    const char* dir = std::getenv("TMPDIR");
    std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/granflow-fuzz-table-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    const int fd = mkstemp(buf.data());
    if (fd < 0) {
        std::perror("fuzz_table: mkstemp");
        std::abort();
    }
    close(fd);
    g_path = buf.data();
    std::atexit(remove_file);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FILE* f = std::fopen(g_path.c_str(), "wb");
    if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
        std::perror("fuzz_table: cannot write the temporary table");
        std::abort();
    }
    try {
        const granflow::CoefficientTable t = granflow::CoefficientTable::load(g_path);
        const double lo = t.phi_min(), hi = t.phi_max();
        const std::vector<double> phi = {lo, 0.5 * (lo + hi), hi};
        std::vector<granflow::Coefficients> out(phi.size());
        t.evaluate(phi, out);
        for (double p : phi) (void)t.error_estimate(p);
    } catch (const granflow::Error&) {
    }
    try {
        const granflow::FullAverageTable t = granflow::FullAverageTable::load(g_path);
        const double lo = t.phi_min(), hi = t.phi_max(), mid = 0.5 * (lo + hi);
        for (double p : {lo, mid, hi})
            for (double m : {0.0, 0.7, 3e3}) (void)t.at(p, m);
        // Not a slice: its re-tabulation to 1e-11 doubles the cells of a coarse table's grid for
        // seconds under ASan (8 s for the 15 x 13 seed), which left the fuzzer 5 inputs a second.
        (void)t.m_of_deficit(mid, 0.5 * t.at(mid, 1.0).yield_deficit);
    } catch (const granflow::Error&) {
    }
    return 0;
}
