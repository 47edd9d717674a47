// `granflow figures`: every figure of the paper with data, as PNG and CSV, with the numbers behind
// them checked against independent methods: the exact Carlson coefficients for Figures 4-6 (the
// table's values are the cubature's), Monte Carlo within its error bars, (3.5) = (AD)^1/2 and the
// kinetic theory's closed form for Figure 7, and the chute's wall and centre conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <sstream>

#include "../common/TestSupport.hpp"
#include "granflow/Closures.hpp"
#include "granflow/ExactCoefficients.hpp"

using namespace granflow;

namespace {

// A CSV as columns by name.
std::map<std::string, std::vector<double>> read_csv(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    std::stringstream hs(line);
    for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
    std::map<std::string, std::vector<double>> cols;
    while (std::getline(in, line)) {
        std::stringstream ls(line);
        std::string v;
        for (std::size_t k = 0; std::getline(ls, v, ','); ++k) cols[names.at(k)].push_back(std::stod(v));
    }
    return cols;
}

bool is_png(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    return in && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

const char* kNames[] = {"fig04-A",           "fig05-zeta-over-mu", "fig06-D",         "fig07-stress-ratio",
                        "fig09-chute-b10",   "fig10-chute-b20",    "fig11-chute-b40", "fig12-chute-b40-nuw0.87"};

// One run per test process: with the PNGs (Python, a few seconds) or the data only (~0.1 s).
const std::filesystem::path& figures_dir(bool plots = false) {
    static test::TempDir dirs[2];
    static bool ran[2] = {false, false};
    const test::TempDir& dir = dirs[plots];
    if (!ran[plots]) {
        const auto r = test::run_command(std::string(GRANFLOW_EXE) + " figures " + (plots ? "" : "--no-plot ") +
                                         "--out " + dir.path.string());
        EXPECT_EQ(r.status, 0) << r.out;
        for (const char* n : kNames)
            EXPECT_NE(r.out.find(std::string(n) + (plots ? ".png" : ".csv")), std::string::npos) << n;
        EXPECT_EQ(r.out.find('\r'), std::string::npos) << "no progress bar without a terminal";
        ran[plots] = true;
    }
    return dir.path;
}

}  // namespace

TEST(GranflowFigures, WritesEveryFigureAsPngAndCsv) {
    const auto& d = figures_dir(true);
    for (const char* n : kNames) {
        EXPECT_TRUE(is_png(d / (std::string(n) + ".png"))) << n;
        EXPECT_GT(read_csv(d / (std::string(n) + ".csv")).size(), 1u) << n;
    }
    EXPECT_TRUE(std::filesystem::exists(d / "figures.json"));
    for (const char* run : {"fig07", "fig09", "fig10", "fig11", "fig12"})
        EXPECT_TRUE(std::filesystem::exists(d / "runs" / run / "summary.json")) << run;
}

TEST(GranflowFigures, CoefficientFiguresAgreeWithTheExactReductionAndMonteCarlo) {
    const auto& d = figures_dir();
    for (auto [name, q] : {std::pair{"fig04-A", "A"}, {"fig05-zeta-over-mu", "zeta_over_mu"}, {"fig06-D", "D"}}) {
        auto c = read_csv(d / (std::string(name) + ".csv"));
        const auto& phi = c["phi_deg"];
        ASSERT_GT(phi.size(), 400u) << name;
        EXPECT_EQ(phi.front(), 0.01);
        EXPECT_EQ(phi.back(), 90.0);
        int beyond = 0;
        for (std::size_t i = 0; i < phi.size(); ++i) {
            if (i % 10 == 0 || i + 1 == phi.size()) {
                const Coefficients e = exact_coefficients(phi[i]).value;
                const double want = std::string(q) == "A" ? e.A : std::string(q) == "D" ? e.D : e.B / e.A;
                EXPECT_NEAR(c[q][i] / want, 1.0, 1e-12) << name << " at " << phi[i];
            }
            if (std::fabs(c[std::string(q) + "_mc"][i] - c[std::string(q) + "_exact"][i]) >
                4 * c[std::string(q) + "_mc_stderr"][i])
                ++beyond;
        }
        EXPECT_LE(beyond, 2) << name << ": Monte Carlo beyond 4 sigma (expect ~0.03 of 422)";
    }
}

TEST(GranflowFigures, Figure7IsTheClosedFormAgainstKineticTheory) {
    auto c = read_csv(figures_dir() / "fig07-stress-ratio.csv");
    for (double phi : {20.0, 25.0}) {
        const Coefficients e = exact_coefficients(phi).value;
        const auto& col = c[phi == 20 ? "savage_phi20" : "savage_phi25"];
        ASSERT_FALSE(col.empty());
        for (double r : col) EXPECT_NEAR(r, std::sqrt(e.A * e.D), 1e-9);  // (3.5), flat in nu
    }
    // Nearly elastic disks: tau/p = sqrt(8 (1 - e_r)/pi) G sqrt(1 + (pi/8)(1 + 1/G)^2)/(1 + 2G), G (2.46).
    for (std::size_t i = 0; i < c["nu"].size(); ++i) {
        const double nu = c["nu"][i], r = 1 - nu / 0.9, G = nu * (16 - 7 * nu) / (16 * r * r);
        for (double er : {0.7, 0.8}) {
            const double want = std::sqrt(8 * (1 - er) / std::numbers::pi) * G *
                                std::sqrt(1 + std::numbers::pi / 8 * (1 + 1 / G) * (1 + 1 / G)) / (1 + 2 * G);
            EXPECT_NEAR(c[er == 0.7 ? "kinetic_e0.7" : "kinetic_e0.8"][i], want, 1e-12 * want) << nu;
        }
    }
}

TEST(GranflowFigures, ChuteFiguresMeetTheirWallAndCentreConditions) {
    for (auto [name, b, nuw] : {std::tuple{"fig09-chute-b10", 10.0, 0.86}, {"fig10-chute-b20", 20.0, 0.86},
                                {"fig11-chute-b40", 40.0, 0.86}, {"fig12-chute-b40-nuw0.87", 40.0, 0.87}}) {
        auto c = read_csv(figures_dir() / (std::string(name) + ".csv"));
        ASSERT_GT(c["eta_over_d"].size(), 100u);
        EXPECT_EQ(c["eta_over_d"].front(), 0.0);  // the wall first
        EXPECT_NEAR(c["eta_over_d"].back(), b, 1e-12 * b);
        EXPECT_EQ(c["u_minus_us"].front(), 0.0);
        EXPECT_NEAR(c["nu"].front(), nuw, 1e-12);
        EXPECT_NEAR(c["nu"].back(), 0.89, 1e-9) << name;  // nu_c at the centre, where T = 0
        EXPECT_LT(c["T"].back(), 1e-9 * c["T"].front());
        for (std::size_t i = 1; i < c["u_minus_us"].size(); ++i) EXPECT_GE(c["u_minus_us"][i], c["u_minus_us"][i - 1]);
    }
}

TEST(GranflowFigures, NoPlotWritesCsvOnlyAndABadTableWritesNothing) {
    const auto& d = figures_dir(false);
    for (const char* n : kNames) {
        EXPECT_TRUE(std::filesystem::exists(d / (std::string(n) + ".csv"))) << n;
        EXPECT_FALSE(std::filesystem::exists(d / (std::string(n) + ".png"))) << n;
    }
    // The manifest lists no PNG that was never drawn; its CSV paths are relative to its folder.
    std::ifstream mf(d / "figures.json");
    const std::string manifest((std::istreambuf_iterator<char>(mf)), {});
    EXPECT_EQ(manifest.find(".png"), std::string::npos) << manifest;
    EXPECT_NE(manifest.find("\"csv\": \"fig04-A.csv\""), std::string::npos) << manifest;
    // Nothing but the outputs: no staging folder or temporaries left behind.
    for (const auto& e : std::filesystem::directory_iterator(d))
        EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
    test::TempDir e;
    const auto out = e.path / "figs";
    const auto r = test::run_command(std::string(GRANFLOW_EXE) + " figures --table /nonexistent/t.h5 --out " + out.string());
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.out.find("/nonexistent/t.h5"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(GranflowFigures, ShowsProgressOnATerminal) {
    // util-linux `script` gives the command a pseudo-terminal (standard input /dev/null, as under CI).
    test::TempDir d;
    const auto r = test::run_command("script -qec '" + std::string(GRANFLOW_EXE) + " figures --no-plot --out " +
                                     d.path.string() + "' /dev/null </dev/null");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("granflow figures: [1/8] Figure 4"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("[8/8] Figure 12"), std::string::npos) << r.out;
}
