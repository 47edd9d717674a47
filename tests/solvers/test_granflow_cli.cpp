// The granflow command as a user runs it: `granflow coefficients` from the shipped table and
// from the exact source, the same keys as `tablegen point`, and clear errors.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "../common/TestSupport.hpp"
#include "granflow/model/ExactCoefficients.hpp"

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
          Case{"coefficients --phi 20 --source tabel", "--source = 'tabel' is not one of the sources; allowed: \"table\" or \"exact\""},
          Case{"coefficients --phi 20 --table /nonexistent.h5", "--table = '/nonexistent.h5' does not exist; allowed: a regular"},
          Case{"coefficients --phi 20 --table /etc/hostname", "not an HDF5 file"},
          Case{"coefficients --phi 20 --source exact --table /tmp/x.h5", "--table does not apply to --source exact"},
          Case{"coefficients --phi 0.005 --source table", "--phi = 0.005 is outside the allowed range"}}) {
        const auto r = run_granflow(c.args);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
    }
}

TEST(GranflowCli, ClosuresMeetTheirDefinitionsAndTheDenseLimitsOfBetaAndKappa) {
    // The paper's Fig. 7 material (nu0 = 0.5): at every state a = a_v + a_T (2.47), mu = aAd/(beta sqrt T)
    // (2.49), gamma = a beta sqrt(T) D/d (2.54); and as G -> inf (nu -> nu_inf) (2.52) tends to
    // 2 sqrt(pi) A/(1 + pi/8) and (2.53) to 2 (1 + 9 pi/16)/(1 + pi/8), by hand.
    const auto r = run_granflow("closures --scene " GRANFLOW_SOURCE_DIR "/scenes/paper-fig7.toml --nu 0.6,0.8,0.8999999 "
                                "--T 1e-4,1e-3,1e-2");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    const Coefficients e = exact_coefficients(20.0).value;
    EXPECT_NEAR(j["A"].get<double>(), e.A, 1e-12 * e.A);
    const double d = 0.005;
    for (const auto& s : j["states"]) {
        const double a = s["a_Pa"], T = s["T_m2_s2"], beta = s["beta"];
        EXPECT_NEAR(a, s["a_v_Pa"].get<double>() + s["a_T_Pa"].get<double>(), 1e-12 * a);
        EXPECT_NEAR(s["mu_Pa_s"].get<double>(), a * e.A * d / (beta * std::sqrt(T)), 1e-9 * s["mu_Pa_s"].get<double>());
        EXPECT_NEAR(s["gamma_W_m3"].get<double>(), a * beta * std::sqrt(T) * e.D / d, 1e-9 * s["gamma_W_m3"].get<double>());
        EXPECT_EQ(beta, 0.25);  // the paper's constant, the default
    }
    const auto& dense = j["states"][2];
    const double pi = 3.14159265358979323846;
    EXPECT_NEAR(dense["beta_2_52"].get<double>(), 2 * std::sqrt(pi) * e.A / (1 + pi / 8), 1e-6);
    EXPECT_NEAR(dense["k_over_mu_2_53"].get<double>(), 2 * (1 + 9 * pi / 16) / (1 + pi / 8), 1e-6);
}

TEST(GranflowCli, ClosuresRefuseStatesOutsideTheDomain) {
    const std::string scene = " --scene " GRANFLOW_SOURCE_DIR "/scenes/paper-fig9.toml";
    for (auto [args, says] : {std::pair{"--nu 0.65", "nu[0] = 0.65 is outside the allowed range [nu0, nu_inf) = [0.75, 0.9)"},
                              {"--nu 0.8 --T -1", "T[0] = -1"},
                              {"--nu 0.8,x", "--nu[1] = 'x' is not a number; allowed: a comma-separated list"},
                              {"--nu 0.8,1e999", "--nu[1] = '1e999' overflows a double (magnitude at most 1.8e308)"},
                              {"--nu 0.8 --T 1,", "--T[1] = '' is not a number"},
                              {"--nu 0.8,0.85 --T 1,2,3", "--T has 3 entries and --nu 2"}}) {
        const auto r = run_granflow(std::string("closures") + scene + " " + args);
        EXPECT_NE(r.status, 0) << args;
        EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
    }
}

TEST(GranflowCli, UsageErrorsHaveOneFormAndExitTwo) {
    struct Case {
        const char* args;
        const char* says;
    };
    const std::string scene = GRANFLOW_SOURCE_DIR "/scenes/paper-fig9.toml";
    for (const Case& c :
         {Case{"chutee --scene x", "granflow: error: unknown subcommand 'chutee'; did you mean 'chute'?"},
          Case{"shaer", "did you mean 'shear'?"},
          Case{"", "granflow: error: A subcommand is required"},
          Case{"chute --scene " GRANFLOW_SOURCE_DIR "/scenes", "granflow: error: --scene = '" GRANFLOW_SOURCE_DIR
                                                             "/scenes' is a folder"},
          Case{"chute --scene ''", "granflow: error: --scene = '' is an empty path"},
          Case{"shear --scene /dev/null/x", "cannot be read"},
          Case{"chute --scene /dev/zero", "--scene = '/dev/zero' is not a regular file"},
          Case{"chute --scene x --bogus", "granflow: error: The following argument was not expected: --bogus"},
          // CLI11 joins the extras with spaces: an empty one would be named by nothing at all
          Case{"figures ''", "granflow: error: The following argument was not expected: an empty argument '' ("},
          Case{"figures '' x", "The following arguments were not expected: an empty argument '', x ("},
          Case{"coefficients --phi 1e400",
               "--phi = '1e400' overflows a double (magnitude at most 1.8e308); allowed: [0.01, 90] deg"},
          Case{"coefficients --phi 20abc", "--phi = '20abc' is not a number; allowed: [0.01, 90] deg"},
          Case{"chute --scene x --points abc", "granflow: error: "},
          Case{"coefficients --phi 20 --source exakt", "granflow: error: --source = 'exakt'"}}) {
        const auto r = run_granflow(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << "\n" << r.out;
    }
    const auto help = run_granflow("--help");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.out.find("Exit codes: 0 success; 1 the run failed"), std::string::npos) << help.out;
}

TEST(GranflowCli, AnEmptyTablePathIsRefusedNotTakenForTheShippedTable) {
    // Left out, --table and --full-table mean the shipped tables; "" is a path that names nothing.
    test::TempDir t;
    const auto before = test::snapshot(t.path);
    for (auto [args, option] :
         {std::pair{"coefficients --phi 20 --table ''", "--table"},
          {"coefficients --phi 20 --mean-xy 1 --full-table ''", "--full-table"},
          {"figures --no-plot --table '' --out ", "--table"},
          {"figures --no-plot --full-table '' --out ", "--full-table"}}) {
        const std::string cmd = std::string(args) + (std::string(args).ends_with("--out ") ? t.path.string() : "");
        const auto r = run_granflow(cmd);
        EXPECT_EQ(r.status, 2) << cmd << "\n" << r.out;
        EXPECT_NE(r.out.find(std::string("granflow: error: ") + option + " = '' is an empty path; allowed: "),
                  std::string::npos) << cmd << "\n" << r.out;
        EXPECT_NE(r.out.find(std::string("leave ") + option + " out for the shipped one"), std::string::npos) << r.out;
    }
    EXPECT_EQ(test::snapshot(t.path), before);
}

TEST(GranflowCli, EveryNumericOptionStatesItsRange) {
    for (auto [cmd, option, range] : {std::tuple{"chute", "--points", "odd, [17, 200001]"},
                                      {"chute", "--max-points", "[--points, 1000001]"},
                                      {"chute", "--sample-eta", "[0, b/d]"},
                                      {"closures", "--T", "each in (0, inf) m^2/s^2"},
                                      {"coefficients", "--phi", "[0.01, 90]"}}) {
        const auto r = run_granflow(std::string(cmd) + " --help");
        ASSERT_EQ(r.status, 0) << r.out;
        const auto at = r.out.find(option);
        ASSERT_NE(at, std::string::npos) << cmd << " " << option;
        const auto line_end = r.out.find("\n  -", at + 1);
        EXPECT_NE(r.out.substr(at, line_end - at).find(range), std::string::npos) << option << "\n" << r.out;
    }
}

TEST(GranflowCli, CoefficientsAtAFiniteMeanFromTheTableAndByCubatureAgree) {
    // --mean-xy: the full average (2.32) along e_xy, the keys of `tablegen average`; the shipped
    // full-average table against direct cubature, within the table's 1e-10.
    const auto t = run_granflow("coefficients --phi 20 --mean-xy 2.1561");
    const auto d = run_granflow("coefficients --phi 20 --mean-xy 2.1561 --source direct");
    ASSERT_EQ(t.status, 0) << t.out;
    ASSERT_EQ(d.status, 0) << d.out;
    const auto jt = nlohmann::json::parse(t.out), jd = nlohmann::json::parse(d.out);
    EXPECT_EQ(jt["method"], "table");
    EXPECT_EQ(jd["method"], "cubature");
    for (const char* k : {"mean_Delta_over_eps", "yield_deficit_xy", "dissipation_over_a_eps"})
        EXPECT_NEAR(jt[k].get<double>(), jd[k].get<double>(), 1e-10 * jd[k].get<double>()) << k;
    const double h = jd["sigma_over_a"]["xy"].get<double>();
    EXPECT_NEAR(jt["sigma_over_a"]["xy"].get<double>(), h, 1e-10 * h);
    EXPECT_NEAR(h, 0.2454, 1e-4);  // 27% below first order (docs/model.md §5)
    const auto exact = run_granflow("coefficients --phi 20 --mean-xy 2 --source exact");
    EXPECT_EQ(exact.status, 2);
    EXPECT_NE(exact.out.find("no closed form"), std::string::npos) << exact.out;
    const auto mixed = run_granflow("coefficients --phi 20 --mean-xy 2 --table tables/savage1998.h5");
    EXPECT_EQ(mixed.status, 2);
    const auto negative = run_granflow("coefficients --phi 20 --mean-xy -1");
    EXPECT_EQ(negative.status, 2);
    EXPECT_NE(negative.out.find("[0, 1e6]"), std::string::npos) << negative.out;
}

TEST(GranflowCli, AUnitSlipIsWarnedAndTheInputsAreEchoedInSI) {
    // Issue 25 §8: --set material.d=5 (mm meant) solved 5 m grains with exit 0 and no word. It
    // still runs (a warning, not an error), and the terminal and summary.json say what d and b are
    // in metres: b = (b/d) d = 10 x 5 m = 50 m for the paper's Figure 9 channel.
    test::TempDir t;
    const auto r = run_granflow("chute --scene " + std::string(GRANFLOW_SOURCE_DIR) +
                                "/scenes/paper-fig9.toml --set material.d=5 --no-plot --out " + t.path.string() + " 2>&1");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("granflow: warning: --set material.d=5: material.d = 5 m"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  in SI: d = 5 m, b = 50 m, rho_s = "), std::string::npos) << r.out;
    std::ifstream in(t.path / "summary.json");
    const auto j = nlohmann::json::parse(in)["record"]["inputs_si"];
    EXPECT_EQ(j["d_m"].get<double>(), 5.0);
    EXPECT_EQ(j["half_width_m"].get<double>(), 50.0);
    // phi in radians: warned, and the chute's refusal names phi, not the wall friction.
    const auto phi = run_granflow("chute --scene " + std::string(GRANFLOW_SOURCE_DIR) +
                                  "/scenes/paper-fig9.toml --set material.phi_deg=0.35 --no-plot --out " +
                                  (t.path / "phi").string() + " 2>&1");
    EXPECT_EQ(phi.status, 2) << phi.out;
    EXPECT_NE(phi.out.find("granflow: warning: --set material.phi_deg=0.35: material.phi_deg = 0.35 deg"), std::string::npos)
        << phi.out;
    EXPECT_NE(phi.out.find("granflow: error: --set material.phi_deg=0.35: material.phi_deg = 0.35 "), std::string::npos)
        << phi.out;
    // The paper's own material: no warning.
    const auto paper = run_granflow("shear --scene " + std::string(GRANFLOW_SOURCE_DIR) + "/scenes/simple-shear.toml --no-plot --out " +
                                    (t.path / "shear").string() + " 2>&1");
    ASSERT_EQ(paper.status, 0) << paper.out;
    EXPECT_EQ(paper.out.find("warning"), std::string::npos) << paper.out;
    EXPECT_NE(paper.out.find("  in SI: d = 0.005 m, rho_s = "), std::string::npos) << paper.out;
}
