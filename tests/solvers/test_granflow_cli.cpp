// The granflow command as a user runs it: `granflow coefficients` from the shipped table and
// from the exact source, the same keys as `tablegen point`, and clear errors.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/TestSupport.hpp"
#include "granflow/ExactCoefficients.hpp"

using namespace granflow;

namespace {

test::CommandResult run_granflow(const std::string& args) {
    return test::run_command(std::string(GRANFLOW_EXE) + " " + args);
}

}  // namespace

TEST(GranflowCli, CoefficientsFromTheShippedTableWithoutAnyFlag) {
    const auto r = run_granflow("coefficients --phi 25");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], "table");
    const auto e = granflow::exact_coefficients(25.0).value;
    EXPECT_NEAR(j["A"].get<double>(), e.A, 1e-10 * e.A);
    EXPECT_NEAR(j["D"].get<double>(), e.D, 1e-10 * e.D);
    EXPECT_NEAR(j["stress_ratio"].get<double>(), std::sqrt(e.A * e.D), 1e-10);
    for (const char* k : {"A", "A_normal", "B", "D", "zeta_over_mu", "stress_ratio"}) {
        EXPECT_TRUE(j["error"][k].is_number()) << k;
        EXPECT_LT(j["error"][k].get<double>(), 1e-10 * std::fabs(j[k].get<double>())) << k;
    }
}

TEST(GranflowCli, ExactSourceAndTheSameKeysAsTablegen) {
    const auto g = run_granflow("coefficients --phi 20 --source exact");
    ASSERT_EQ(g.status, 0) << g.out;
    const auto jg = nlohmann::json::parse(g.out);
    const auto t = test::run_command(std::string(GRANFLOW_TABLEGEN_EXE) + " point --phi 20 --method exact");
    ASSERT_EQ(t.status, 0) << t.out;
    const auto jt = nlohmann::json::parse(t.out);
    // Every key of tablegen point, with equal values.
    for (const auto& [k, v] : jt.items()) {
        ASSERT_TRUE(jg.contains(k)) << k;
        EXPECT_EQ(jg[k], v) << k;
    }

}

TEST(GranflowCli, BadInputGetsAClearError) {
    struct Case {
        const char* args;
        const char* says;
    };
    for (const Case& c :
         {Case{"coefficients --phi 0", "--phi = 0 is outside the allowed range [0.01, 90] deg"},
          Case{"coefficients --phi abc", "--phi = 'abc' is not a number"},
          Case{"coefficients --phi 20 --source tabel", "coefficients = 'tabel' is not one of: table, exact"},
          Case{"coefficients --phi 20 --table /nonexistent.h5", "'/nonexistent.h5': does not exist"},
          Case{"coefficients --phi 20 --table /etc/hostname", "not an HDF5 file"},
          Case{"coefficients --phi 20 --source exact --table /tmp/x.h5", "--table does not apply to --source exact"},
          Case{"coefficients --phi 0.005 --source table", "--phi = 0.005 is outside the allowed range"}}) {
        const auto r = run_granflow(c.args);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
    }
}
