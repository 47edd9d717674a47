#pragma once
// Helpers shared by the test binaries: temporary directories, running a command, matching an
// error message, and fitting a convergence order.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <functional>
#include <string>
#include <vector>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/io/Hdf5File.hpp"

namespace granflow::test {

/// A fresh directory under /tmp, removed with everything in it at the end of the scope.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        char tmpl[] = "/tmp/granflow-test-XXXXXX";
        path = mkdtemp(tmpl);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
    std::size_t entries() const {
        return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(path), {}));
    }
};

/// Every path below `d` (relative) with its contents ("<dir>" for a folder): compare a folder
/// before and after a run. Empty if `d` does not exist.
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& d) {
    namespace fs = std::filesystem;
    std::map<std::string, std::string> m;
    if (!fs::exists(d)) return m;
    for (const auto& e : fs::recursive_directory_iterator(d)) {
        std::string text;
        if (e.is_regular_file()) {
            std::ifstream in(e.path(), std::ios::binary);
            text.assign(std::istreambuf_iterator<char>(in), {});
        }
        m[fs::relative(e.path(), d).string()] = e.is_directory() ? "<dir>" : text;
    }
    return m;
}

struct CommandResult {
    int status;
    std::string out;  ///< standard output and standard error together
};

/// Runs a shell command and collects its output and exit status.
inline CommandResult run_command(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    const int st = pclose(p);
    return {WEXITSTATUS(st), out};
}

/// f must throw a granflow::Error whose message contains `says`.
inline void expect_error(const std::function<void()>& f, const std::string& says) {
    try {
        f();
        ADD_FAILURE() << "no error; expected one saying: " << says;
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
}

/// Least-squares slope of log(y) against log(x): the observed order of convergence.
inline double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double a = std::log(x[i]), b = std::log(y[i]);
        sx += a, sy += b, sxx += a * a, sxy += a * b;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// A coefficient table in the schema of docs/table-format.md, with exact values; `tweak` may
/// change a dataset (values or shape) just before it is written, or return false to leave it
/// out; `edit` may change the file afterwards.
struct Spec {
    std::vector<double> phi{};
    std::int64_t schema = 1;
    std::function<bool(const std::string&, std::vector<double>&, std::vector<std::size_t>&)> tweak{};
};
inline std::string make_table(const std::filesystem::path& dir, const std::string& name, Spec s = {},
                       const std::function<void(Hdf5File&)>& edit = {}) {
    if (s.phi.empty())
        for (int i = 0; i <= 40; ++i) s.phi.push_back(10.0 + i);
    const std::size_t n = s.phi.size();
    std::vector<double> v[4];
    for (double p : s.phi) {
        const auto e = exact_coefficients(p).value;
        v[0].push_back(e.A), v[1].push_back(e.A_normal), v[2].push_back(e.B), v[3].push_back(e.D);
    }
    const std::string path = (dir / name).string();
    Hdf5File f = Hdf5File::create(path);
    auto put = [&](const std::string& ds, std::vector<double> data) {
        std::vector<std::size_t> dims = {data.size()};
        if (!s.tweak || s.tweak(ds, data, dims)) f.write(ds, data, dims);
    };
    put("phi_deg", s.phi);
    const char* names[4] = {"A", "A_normal", "B", "D"};
    for (int q = 0; q < 4; ++q) {
        put(names[q], v[q]);
        put(std::string(names[q]) + "_error", std::vector<double>(n, 1e-15));
        put(std::string("exact_") + names[q], v[q]);
        put(std::string("exact_") + names[q] + "_error", std::vector<double>(n, 1e-16));
    }
    f.set_attribute("schema_version", s.schema);
    f.set_attribute("generator_version", std::string("test"));
    f.set_attribute("created_utc", std::string("2026-12-14T00:00:00Z"));
    f.set_attribute("method", std::string("cubature"));
    f.set_attribute("grid", std::string("list"));
    f.set_attribute("rel_tol", 1e-12);
    f.set_attribute("mc_samples", std::int64_t{1000});
    f.set_attribute("mc_seed", std::int64_t{1});
    f.set_attribute("n_phi", static_cast<std::int64_t>(n));
    f.set_attribute("phi_min", s.phi.front());
    f.set_attribute("phi_max", s.phi.back());
    if (edit) edit(f);
    f.close();
    return path;
}

}  // namespace granflow::test
