#pragma once
// Helpers shared by the test binaries: temporary directories, running a command, matching an
// error message, and fitting a convergence order.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "granflow/Error.hpp"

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

}  // namespace granflow::test
