// The chute as an experiment runs it (issue 15): the material's a0 (chute.closure = "a0"), wall
// slip (given, Navier, Johnson-Jackson) and a given flow rate (chute.control = "mass_flux").
// Truths: closed forms (a given u_s shifts u uniformly; nu_c = nu_inf - (nu_inf - nu0) e^(-a/a0)),
// an independent quadrature of the sampled profile (GSL Gauss-Legendre over sample(), which
// shoots between the nodes), the wall balances evaluated from sampled T, round trips between the
// modes, and the paper's own mode as the phi' -> 0 limit.
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../common/TestSupport.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"
#include "granflow/app/Scene.hpp"

using namespace granflow;
using namespace granflow::solvers;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kPaperA0 = 466.5235309440003;  // a0 of the paper's b = 10d case [Pa]

ChuteProblem paper(double b_over_d, bool full = false) {
    ChuteProblem p;
    p.coefficients = exact_coefficients(20.0).value;
    p.chute.half_width_d = b_over_d;
    if (full) {
        static const FullAverageTable t = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE);
        p.full_average = t.slice(20.0);
    }
    return p;
}

ChuteProblem with_slip(ChuteProblem p, WallSlip::Law law, double v = 0, double phi = 0, double ew = 0) {
    p.slip.law = law;
    p.slip.velocity = v, p.slip.length_d = v;
    p.slip.specularity = phi, p.slip.restitution = ew;
    return p;
}

// The paper's material with its own a0 given (chute.closure = "a0"), at b/d.
ChuteProblem given_a0(double b_over_d, double a0 = kPaperA0) {
    ChuteProblem q = paper(b_over_d);
    q.chute.closure = ChuteClosure::A0;
    q.material.a0 = a0;
    return q;
}

ChuteProblem johnson_jackson(double delta_deg, double phi, double ew, bool full = false) {
    ChuteProblem p = with_slip(paper(10, full), WallSlip::Law::JohnsonJackson, 0, phi, ew);
    p.chute.wall_friction_deg = delta_deg;
    return p;
}

// 2 rho_s int_0^b nu u deta from sampled values, by 32-point Gauss-Legendre on panels that are
// thin at the wall (the layers) and wider inward: independent of the solver's trapezoid in i.
double flux_by_quadrature(const ChuteProblem& p, const ChuteSolution& s) {
    const double d = p.material.d, b = p.b();
    gsl_integration_glfixed_table* gl = gsl_integration_glfixed_table_alloc(32);
    std::vector<double> edges = {0};
    for (double e = 0.05 * d; e < b; e *= 2) edges.push_back(e);
    edges.push_back(b);
    double total = 0;
    for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
        std::vector<double> eta(32), w(32);
        for (int i = 0; i < 32; ++i) gsl_integration_glfixed_point(edges[k], edges[k + 1], i, &eta[i], &w[i], gl);
        const auto smp = sample(p, s, eta);
        for (int i = 0; i < 32; ++i) total += w[i] * smp[i].nu * (smp[i].u_minus_us + s.slip_velocity);
    }
    gsl_integration_glfixed_table_free(gl);
    return 2 * p.material.rho_s * total;
}

}  // namespace

TEST(ChuteExperiment, AGivenSlipShiftsTheVelocityUniformly) {
    // The slip enters no equation: every profile is the paper's, u = (u - u_s) + u_s, and the flux
    // grows by exactly 2 rho_s u_s int nu dy = 2 rho_s u_s nu_mean b.
    const ChuteRun none = solve_chute_to_tolerance(with_slip(paper(10), WallSlip::Law::Given, 0.0), 1e-9);
    const ChuteRun slip = solve_chute_to_tolerance(with_slip(paper(10), WallSlip::Law::Given, 0.25), 1e-9);
    ASSERT_EQ(none.solution.y.size(), slip.solution.y.size());
    for (std::size_t i = 0; i < none.solution.y.size(); ++i) {
        EXPECT_EQ(slip.solution.u_minus_us[i], none.solution.u_minus_us[i]);
        EXPECT_EQ(slip.solution.T[i], none.solution.T[i]);
    }
    EXPECT_EQ(slip.solution.slip_velocity, 0.25);
    const auto& s = slip.solution;
    const double rho = paper(10).material.rho_s, b = paper(10).b();
    EXPECT_NEAR(s.mass_flux - none.solution.mass_flux, 2 * rho * 0.25 * s.nu_mean * b, 1e-9 * s.mass_flux);
    EXPECT_NEAR(s.mean_velocity, s.mass_flux / (2 * rho * s.nu_mean * b), 1e-14 * s.mean_velocity);
    // With no slip law at all nothing of the flux is reported.
    EXPECT_TRUE(std::isnan(solve_chute_to_tolerance(paper(10), 1e-8).solution.mass_flux));
}

TEST(ChuteExperiment, TheFluxIsTheQuadratureOfTheProfile) {
    for (bool full : {false, true}) {
        for (auto law : {WallSlip::Law::Navier, WallSlip::Law::JohnsonJackson}) {
            const ChuteProblem p = law == WallSlip::Law::Navier ? with_slip(paper(10, full), law, 1.5)
                                                                : johnson_jackson(10, 0.1, 0.9, full);
            const ChuteRun r = solve_chute_to_tolerance(p, 1e-10);
            const double Q = flux_by_quadrature(p, r.solution);
            EXPECT_NEAR(r.solution.mass_flux, Q, 1e-8 * Q) << "full " << full << " law " << static_cast<int>(law);
            // Navier at first order: u_s = l |du/dy|_w with |du/dy|_w = a tan(delta)/mu_w (4.11),
            // mu_w = a A d/(beta s_w) (2.49): u_s = l tan(delta) beta s_w/(A d), l = 1.5 d.
            if (law == WallSlip::Law::Navier && !full)
                EXPECT_NEAR(r.solution.slip_velocity,
                            1.5 * std::tan(18.88 * kDeg) * p.model.beta * r.solution.s.back() / p.coefficients.A,
                            1e-8 * r.solution.slip_velocity);
        }
    }
}

TEST(ChuteExperiment, NuWallToFluxToNuWallRoundTrips) {
    // Solve at nu_w, take the flux, solve for that flux from another first guess: nu_w back to
    // 1e-8, for both closures and both slip laws that couple (Navier through du/dy_w, JJ in the solve).
    for (bool full : {false, true}) {
        for (auto law : {WallSlip::Law::Navier, WallSlip::Law::JohnsonJackson}) {
            ChuteProblem p = law == WallSlip::Law::Navier ? with_slip(paper(10, full), law, 1.0)
                                                          : johnson_jackson(10, 0.1, 0.9, full);
            p.chute.nu_wall = 0.865;
            const double Q = solve_chute_to_tolerance(p, 1e-8).solution.mass_flux;
            p.chute.nu_wall = 0.85;  // the first guess
            const FluxRun f = solve_chute_for_flux(p, Q, 1e-8);
            EXPECT_NEAR(f.nu_wall, 0.865, 1e-8 * 0.865) << "full " << full << " law " << static_cast<int>(law);
            EXPECT_EQ(f.run.solution.nu.back(), f.nu_wall);
            EXPECT_LE(f.solves, 20);
        }
    }
}

TEST(ChuteExperiment, TheA0ClosureRoundTripsWithThePapers) {
    // nu_center -> a0 -> nu_center, at 15d where nu_c = 0.89 needs a0 = a/L_c of its own, and
    // a0 -> nu_c -> a0 at the paper's a0 and 15d; the profiles agree too. (The full average's
    // branch ends near 18.9d.)
    for (bool full : {false, true}) {
        const ChuteProblem p = paper(15, full);
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-9);
        ChuteProblem q = p;
        q.chute.closure = ChuteClosure::A0;
        q.material.a0 = r.solution.a0;
        const ChuteRun g = solve_chute_to_tolerance(q, 1e-9);
        EXPECT_NEAR(g.solution.nu_center, 0.89, 1e-8 * (0.9 - 0.89)) << full;
        EXPECT_NEAR(g.solution.a, r.solution.a, 1e-8 * r.solution.a);
        EXPECT_NEAR(g.solution.u_minus_us.front(), r.solution.u_minus_us.front(), 1e-8 * r.solution.u_minus_us.front());
        q.material.a0 = kPaperA0;
        const ChuteRun h = solve_chute_to_tolerance(q, 1e-9);
        ChuteProblem back = p;
        back.chute.nu_center = h.solution.nu_center;
        EXPECT_NEAR(solve_chute_to_tolerance(back, 1e-9).solution.a0, kPaperA0, 1e-8 * kPaperA0) << full;
    }
}

TEST(ChuteExperiment, AGivenA0AtTheWidthsTheClosureAllowsAndAClearRefusalBeyond) {
    ChuteProblem q = given_a0(105);
    try {
        solve_chute_to_tolerance(q, 1e-8);
        ADD_FAILURE() << "b = 105d with the paper's a0 puts nu_c within ~4e-14 of nu_inf: refused";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "chute.half_width_d");
        const std::string w = e.what();
        EXPECT_NE(w.find("about "), std::string::npos) << w;
        // The widest b it names solves (just inside), with nu_c representable and (4.10) met.
        const double widest = std::stod(e.allowed().substr(e.allowed().find("about ") + 6));
        EXPECT_GT(widest, 90);
        EXPECT_LT(widest, 105);
        q.chute.half_width_d = 0.98 * widest;
        const ChuteRun r = solve_chute_to_tolerance(q, 1e-8);
        EXPECT_LE(r.error_estimate, 1e-8);
        EXPECT_GE(0.9 - r.solution.nu_center, ChuteProblem::kMinCenterGap);
    }
}

TEST(ChuteExperiment, TheJohnsonJacksonWallBalancesHoldOnTheSolution) {
    // Energy (J.5): k T'_w = 2 a A d (kappa/beta) s'_w = phi' C s_w u_s^2 - (1 - e_w^2) C s_w^3,
    // C = rho_s G_w/sqrt(2 pi), with s'_w from T sampled next to the wall (shooting between the
    // nodes, a five-point one-sided difference in eta): not the solver's 7-point slope in i.
    for (bool full : {false, true}) {
        const ChuteProblem p = johnson_jackson(10, 0.1, 0.9, full);
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-10);
        const auto& s = r.solution;
        const Model m = p.closure_model();
        const double C = p.material.rho_s * m.G(0.86) / std::sqrt(2 * std::numbers::pi), sw = s.s.back();
        const double h = 0.005 * p.material.d;
        const auto smp = sample(p, s, {0, h, 2 * h, 3 * h, 4 * h});
        std::vector<double> sv;
        for (const auto& x : smp) sv.push_back(std::sqrt(x.T));
        const double ds_deta = (-25 * sv[0] + 48 * sv[1] - 36 * sv[2] + 16 * sv[3] - 3 * sv[4]) / (12 * h);
        const double kTw = 2 * s.a * p.coefficients.A * p.material.d * (m.kappa(0.86) / m.beta(0.86)) * (-ds_deta);
        const double slip_work = 0.1 * C * sw * s.slip_velocity * s.slip_velocity, loss = (1 - 0.81) * C * sw * sw * sw;
        EXPECT_NEAR(kTw, slip_work - loss, 1e-6 * slip_work) << full;
        EXPECT_GT(kTw, 0);  // the wall heats the flow
    }
}

TEST(ChuteExperiment, AsTheWallTurnsSpecularTheSlipDivergesAndThePaperReturns) {
    // At delta = 18.8 deg the paper's problem has a solution; with phi' -> 0 tau_c -> 0 as
    // phi'^1/2 and u_s -> infinity as phi'^-1/2, while a and the profiles tend to the paper's.
    const ChuteProblem paper_p = [] {
        ChuteProblem p = paper(10);
        p.chute.wall_friction_deg = 18.8;
        return p;
    }();
    const ChuteRun ref = solve_chute_to_tolerance(paper_p, 1e-9);
    const ChuteRun r6 = solve_chute_to_tolerance(johnson_jackson(18.8, 1e-6, 0.9), 1e-9);
    const ChuteRun r8 = solve_chute_to_tolerance(johnson_jackson(18.8, 1e-8, 0.9), 1e-9);
    EXPECT_NEAR(r8.solution.slip_velocity / r6.solution.slip_velocity, 10, 0.05);
    const double d6 = std::fabs(r6.solution.a / ref.solution.a - 1), d8 = std::fabs(r8.solution.a / ref.solution.a - 1);
    EXPECT_LT(d8, d6);
    EXPECT_NEAR(d6 / d8, 10, 0.5);  // a - a_paper ~ tau_c ~ phi'^1/2
    EXPECT_NEAR(r8.solution.u_minus_us.front(), ref.solution.u_minus_us.front(), 1e-3 * ref.solution.u_minus_us.front());
}

TEST(ChuteExperiment, AJohnsonJacksonWallBeyondYieldIsRefused) {
    // At the paper's delta tan(delta) is 3.4e-5 below sin(phi): phi' = 0.01 puts the wall beyond.
    test::expect_error([] { solve_chute_to_tolerance(johnson_jackson(18.88, 0.01, 0.9), 1e-8); },
                       "is beyond yield, sin(phi) = 0.342");
}

TEST(ChuteExperiment, AFluxOutsideTheModelsRangeNamesTheRange) {
    ChuteProblem p = with_slip(paper(10), WallSlip::Law::Navier, 1.0);
    const double Q86 = solve_chute_to_tolerance(p, 1e-8).solution.mass_flux;
    for (double target : {1e4, 1e-6}) {
        try {
            solve_chute_for_flux(p, target, 1e-8);
            ADD_FAILURE() << target;
        } catch (const BadInput& e) {
            EXPECT_EQ(e.key(), "chute.mass_flux");
            // allowed = "[Qmin, Qmax] kg/(m s) at b/d = 10": the flux at nu_w = 0.86 lies inside.
            const std::string a = e.allowed();
            const double lo = std::stod(a.substr(1)), hi = std::stod(a.substr(a.find(", ") + 2));
            EXPECT_LT(lo, Q86) << e.what();
            EXPECT_GT(hi, Q86) << e.what();
            EXPECT_FALSE(target >= lo && target <= hi);
        }
    }
    test::expect_error([] { solve_chute_for_flux(paper(10), 10, 1e-8); }, "chute.slip = \"none\"");
}

namespace {

Scene chute_scene(const std::vector<std::string>& sets) {
    return parse_scene("[material]\nphi_deg = 20.0\n[model]\ncoefficients = \"exact\"\n[chute]\nhalf_width_d = 10\n",
                       "<test>", sets);
}

void expect_bad(const std::vector<std::string>& sets, const std::string& key, const std::string& says) {
    try {
        const Scene s = chute_scene(sets);
        chute_problem(s);
        ADD_FAILURE() << "no error for " << key;
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
}

}  // namespace

TEST(ChuteExperiment, EveryNewKeysBadValueNamesTheKeyTheValueAndTheRange) {
    expect_bad({"material.a0=50"}, "material.a0", "chute.closure = \"a0\"");
    expect_bad({"chute.closure=\"a0\"", "chute.nu_center=0.89", "material.a0=50"}, "chute.nu_center", "nu_c follows");
    expect_bad({"chute.closure=\"a0\"", "material.a0=0"}, "material.a0", "(0, inf) Pa");
    expect_bad({"chute.closure=\"a0\""}, "material.a0", "is missing");
    expect_bad({"chute.closure=\"bogus\""}, "chute.closure", "\"nu_center\"");
    expect_bad({"chute.control=\"flow\""}, "chute.control", "\"mass_flux\"");
    expect_bad({"chute.mass_flux=10"}, "chute.mass_flux", "chute.control = \"mass_flux\"");
    expect_bad({"chute.control=\"mass_flux\"", "chute.slip=\"given\"", "chute.slip_velocity=0.1"}, "chute.mass_flux",
               "is missing");
    expect_bad({"chute.control=\"mass_flux\"", "chute.mass_flux=10"}, "chute.slip", "\"navier\"");
    expect_bad({"chute.control=\"mass_flux\"", "chute.mass_flux=-1"}, "chute.mass_flux", "(0, 1e9] kg/(m s)");
    expect_bad({"chute.slip=\"sticky\""}, "chute.slip", "\"johnson-jackson\"");
    expect_bad({"chute.slip=\"given\""}, "chute.slip_velocity", "is missing");
    expect_bad({"chute.slip=\"given\"", "chute.slip_velocity=-0.1"}, "chute.slip_velocity", "[0, 1e6] m/s");
    expect_bad({"chute.slip=\"navier\"", "chute.slip_length_d=1", "chute.specularity=0.5"}, "chute.specularity",
               "chute.slip = \"johnson-jackson\"");
    expect_bad({"chute.slip=\"johnson-jackson\"", "chute.specularity=0", "chute.wall_restitution=0.9"},
               "chute.specularity", "(0, 1]");
    expect_bad({"chute.slip=\"johnson-jackson\"", "chute.specularity=0.5", "chute.wall_restitution=1.5"},
               "chute.wall_restitution", "[0, 1]");
    expect_bad({"chute.slip=\"johnson-jackson\"", "chute.specularity=0.5"}, "chute.wall_restitution", "is missing");
}

TEST(ChuteExperiment, TheCliRefusesAnUnusedKeyAndLeavesTheFolderAsItWas) {
    // The user's report: --set material.a0=50 was ignored without a word. Now it is an error (exit
    // 2) naming the key and the closure that would use it, and nothing is written.
    test::TempDir t;
    std::ofstream(t.path / "summary.json") << "an earlier run";
    const auto before = test::snapshot(t.path);
    const std::string scene = std::string(GRANFLOW_SOURCE_DIR) + "/scenes/paper-fig9.toml";
    for (const std::string set : {"--set material.a0=50", "--set 'chute.control=\"mass_flux\"' --set chute.mass_flux=10",
                                  "--set 'chute.slip=\"johnson-jackson\"' --set chute.specularity=2"}) {
        const auto r = test::run_command(std::string(GRANFLOW_EXE) + " chute --no-plot --scene " + scene + " " + set +
                                         " --out " + t.path.string());
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find("granflow: error: "), std::string::npos) << r.out;
        EXPECT_EQ(test::snapshot(t.path), before) << set;
    }
}

TEST(ChuteExperiment, AGivenA0HasANarrowestChannelToo) {
    // a > a0 L_w is needed for nu_w < nu_c; a <= rho_s g nu_inf b/tan(delta), so at 4d the paper's
    // a0 (a0 L_w = 616.6 Pa against at most 516 Pa) leaves no solution: a BadInput naming nu_wall
    // with the nu_w that would do. Just above the bound (5.2d, measured limit 5.0d) it solves.
    ChuteProblem q = given_a0(4);
    try {
        solve_chute_to_tolerance(q, 1e-8);
        ADD_FAILURE() << "4d with the paper's a0";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "chute.nu_wall");
        // a0 L_w = 466.5235 ln(0.15/0.04) = 616.6302 Pa, rho_s g nu_inf b/tan(delta) = 516.34 Pa.
        EXPECT_NEAR(kPaperA0 * std::log(0.15 / (0.9 - 0.86)), 616.6302, 1e-4);
        // The message prints them to six digits (issue 25 §8).
        EXPECT_NE(std::string(e.what()).find("= 616.63 Pa"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("= 516.336 Pa"), std::string::npos) << e.what();
    }
    q.chute.half_width_d = 5.2;
    const ChuteRun r = solve_chute_to_tolerance(q, 1e-8);
    EXPECT_GT(r.solution.a, kPaperA0 * std::log(0.15 / 0.04));
    EXPECT_LT(r.solution.nu.back(), r.solution.nu_center);
    // A large a0 in a wide channel: the continuation starts where the narrow channel has a solution.
    // (The continuation used to start at 16d, where such a material has no solution.)
    q.material.a0 = 10 * kPaperA0, q.chute.half_width_d = 80;
    const ChuteRun w = solve_chute_to_tolerance(q, 1e-8);
    EXPECT_LE(w.error_estimate, 1e-8);
    EXPECT_LT(w.solution.nu.back(), w.solution.nu_center);
}

TEST(ChuteExperiment, ASmallGivenFluxWithAGivenA0FindsAWallNearTheCentre) {
    // As nu_w -> nu_c the flux -> 0 (Navier: u_s ~ |du/dy|_w -> 0): a small flux puts nu_w just
    // below the nu_c it implies; the root-find's overshoots past nu_c are failures it steps back from.
    ChuteProblem p = with_slip(paper(10), WallSlip::Law::Navier, 1.0);
    p.chute.closure = ChuteClosure::A0;
    p.material.a0 = kPaperA0;
    const FluxRun f = solve_chute_for_flux(p, 0.1, 1e-8);
    EXPECT_LT(f.nu_wall, f.run.solution.nu_center);
    EXPECT_GT(f.nu_wall, 0.88);
}
