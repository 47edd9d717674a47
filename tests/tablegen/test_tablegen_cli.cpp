// The tablegen command line as a user runs it: JSON keys, and clear errors for bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Run {
    int status;
    std::string out;
};

Run shell(const std::string& command) {
    const std::string cmd = command + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    const int st = pclose(p);
    return {WEXITSTATUS(st), out};
}

Run tablegen(const std::string& args) { return shell(std::string(GRANFLOW_TABLEGEN_EXE) + " " + args); }

}  // namespace

TEST(TablegenCli, PointPrintsTheDocumentedKeys) {
    for (const char* m : {"exact", "cubature", "montecarlo", "sobol"}) {
        const auto r = tablegen(std::string("point --phi 25 --method ") + m + " --samples 20000 --rel-tol 1e-8");
        ASSERT_EQ(r.status, 0) << r.out;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["method"], m);
        EXPECT_EQ(j["phi_deg"], 25.0);
        for (const char* k : {"A", "A_normal", "B", "D", "zeta_over_mu", "stress_ratio"}) {
            EXPECT_TRUE(j[k].is_number()) << k;
            EXPECT_TRUE(j["error"][k].is_number()) << k;
        }
        EXPECT_GT(j["evaluations"].get<long>(), 0);
        EXPECT_NEAR(j["stress_ratio"].get<double>(), 0.4049, 0.01);  // (A D)^(1/2) at 25 deg, Fig. 7
    }
}

TEST(TablegenCli, BadInputGetsAClearError) {
    struct Case {
        const char* args;
        const char* says;
    };
    for (const Case& c : {Case{"point --phi 0 --method exact", "phi_deg = 0 is outside the allowed range [0.01, 90]"},
                          Case{"point --phi -3 --method exact", "outside the allowed range"},
                          Case{"point --phi 90.5 --method exact", "phi_deg = 90.5"},
                          Case{"point --phi nan --method exact", "outside the allowed range"},
                          Case{"point --phi abc --method exact", "--phi = abc is not a number; allowed: angles in [0.01, 90] deg"},
                          Case{"point --phi 20 --method cubature --rel-tol x", "--rel-tol = x is not a number; allowed: [1e-12, 0.1]"},
                          Case{"point --phi 1e400 --method exact", "outside the allowed range"},
                          Case{"point --phi 20 --method simpson", "is not one of: exact, cubature, montecarlo, sobol"},
                          Case{"point --phi 20 --method cubature --rel-tol 1e-14", "rel_tol = 1e-14"},
                          Case{"table --phi 1,2 --step 1 -o /tmp/x.h5", "cannot be combined"},
                          Case{"table --phi-min 1 --phi-max 2 -o /tmp/x.h5", "exactly one of --step"},
                          Case{"table --phi 1,2 -o /nonexistent/dir/x.h5", "does not exist"}}) {
        const auto r = tablegen(c.args);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
    }
}

TEST(TablegenCli, TableShowsProgressOnATerminalAndIsQuietOtherwise) {
    const std::string out = "/tmp/granflow-cli-progress.h5";
    const std::string args = "table --phi 1,20,90 --rel-tol 1e-8 --mc-samples 10000 -o " + out;
    const auto quiet = tablegen(args);
    ASSERT_EQ(quiet.status, 0) << quiet.out;
    EXPECT_EQ(quiet.out, "");
    // util-linux `script` gives the command a pseudo-terminal.
    const auto tty = shell("script -qec '" + std::string(GRANFLOW_TABLEGEN_EXE) + " " + args + "' /dev/null");
    ASSERT_EQ(tty.status, 0) << tty.out;
    EXPECT_NE(tty.out.find("[========================================] 6/6"), std::string::npos) << tty.out;
    std::remove(out.c_str());
}
