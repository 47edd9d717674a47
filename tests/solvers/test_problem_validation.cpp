// A chute problem checks itself: calling the solver library directly with an impossible problem
// is a BadInput that names the field, never T_w = 0 or a singular Newton matrix.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

ChuteProblem paper() {
    ChuteProblem p;
    p.coefficients = exact_coefficients(20.0).value;
    return p;
}

// solve_chute(p) must throw a BadInput naming `key`.
void expect_refused(const ChuteProblem& p, const std::string& key, const std::string& says = "") {
    try {
        solve_chute(p, 101);
        ADD_FAILURE() << "no error for " << key;
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        if (!says.empty()) {
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    }
}

}  // namespace

TEST(ChuteProblemValidation, NamesTheFieldOfEveryImpossibleProblem) {
    ChuteProblem p = paper();
    p.chute.nu_wall = p.chute.nu_center;  // no layer at all: T_w = 0
    expect_refused(p, "chute.nu_wall", "(nu0, nu_center) = (0.75, 0.89)");
    p = paper();
    p.chute.nu_wall = 0.95;  // above nu_inf = 0.9
    expect_refused(p, "chute.nu_wall");
    p = paper();
    p.chute.nu_center = 0.9;  // at nu_inf, where a_v and G diverge
    expect_refused(p, "chute.nu_center", "(nu_wall, nu_inf) = (0.86, 0.9)");
    p = paper();
    p.coefficients = Coefficients{};
    p.coefficients.A = std::nan("");  // not loaded
    expect_refused(p, "coefficients.A", "not loaded");
    p = paper();
    p.coefficients.D = 0;
    expect_refused(p, "coefficients.D");
    p = paper();
    p.chute.wall_friction_deg = 19;  // above arctan(sin 20 deg) = 18.8817 deg
    expect_refused(p, "chute.wall_friction_deg", "cannot exceed");
    // Below the simple-shear ratio nothing heats the flow; the refusal names the wall that does
    // (issue 25 §8).
    p.chute.wall_friction_deg = 10;
    expect_refused(p, "chute.wall_friction_deg", "chute.slip = \"johnson-jackson\" is the wall that supplies it");
    p = paper();
    p.material.rho_s = 0;
    expect_refused(p, "material.rho_s");
    p = paper();
    p.chute.half_width_d = -1;
    expect_refused(p, "chute.half_width_d");
    p = paper();
    p.chute.g = std::nan("");
    expect_refused(p, "chute.g");
}

TEST(ChuteProblemValidation, TheRefinementChecksToo) {
    ChuteProblem p = paper();
    p.chute.nu_wall = p.chute.nu_center;
    EXPECT_THROW(solve_chute_to_tolerance(p, 1e-8), BadInput);
    EXPECT_THROW(solve_chute_extrapolated(p, 101), BadInput);
    EXPECT_THROW(solve_chute_to_tolerance(paper(), 0.5), BadInput);  // rel_tol outside [1e-12, 1e-2]
}

TEST(ChuteProblemValidation, TheScenePutsWhereAValueCameFromInFront) {
    const Scene s = parse_scene("[chute]\nnu_wall = 0.8\n", "s.toml", {"chute.nu_center=0.79"});
    try {
        chute_problem(s);
        FAIL() << "no error";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "chute.nu_wall");
        EXPECT_EQ(std::string(e.what()).rfind("scene 's.toml': chute.nu_wall = 0.8", 0), 0u) << e.what();
    }
}

TEST(ChuteProblemValidation, AFrictionAngleThatAdmitsNoWallIsNamed) {
    // Issue 25 §8: at phi = 0.35 deg (0.35 rad meant) the first order's simple-shear ratio
    // (AD)^1/2 is above sin(phi), so no wall friction is admissible: that is phi's doing, and the
    // BadInput names material.phi_deg, not chute.wall_friction_deg (which no value could fix).
    ChuteProblem p = paper();
    p.material.phi_deg = 0.35;
    p.coefficients = exact_coefficients(0.35).value;
    ASSERT_GT(std::sqrt(p.coefficients.A * p.coefficients.D), std::sin(0.35 * M_PI / 180));  // the truth it rests on
    for (double delta : {18.88, 0.3}) {  // above arctan(sin phi) = 0.35 deg, and below it
        p.chute.wall_friction_deg = delta;
        expect_refused(p, "material.phi_deg");
    }
    // The same from a scene, where the wall friction is checked against phi's range only once
    // the coefficients are known; the origin is the --set of phi.
    const Scene s = parse_scene("[chute]\nhalf_width_d = 10\n", "s.toml", {"material.phi_deg=0.35", "model.coefficients=exact"});
    try {
        chute_problem(s);
        FAIL() << "no error";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "material.phi_deg") << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("--set material.phi_deg=0.35: ", 0), 0u) << e.what();
    }
    // Above 18.414 deg the first order admits a window, and a Johnson-Jackson wall (heated by its
    // slip work) is not refused for phi.
    p = paper();
    EXPECT_NO_THROW(p.validate());
    p.material.phi_deg = 0.35, p.coefficients = exact_coefficients(0.35).value, p.chute.wall_friction_deg = 0.3;
    p.slip.law = WallSlip::Law::JohnsonJackson, p.slip.specularity = 0.1, p.slip.restitution = 0.9;
    EXPECT_NO_THROW(p.validate());
}

TEST(ChuteProblemValidation, MessagesAreOneLineWithSixDigitNumbers) {
    // Issue 25 §8: errors stay one line of reasonable length, computed numbers at %.6g.
    ChuteProblem p = paper();
    p.chute.wall_friction_deg = 19;  // above arctan(sin 20 deg)
    try {
        p.validate();
        FAIL() << "no error";
    } catch (const BadInput& e) {
        // The bound prints exactly, for a program to use: degrees(atan(sin(20 deg))) by Python.
        EXPECT_EQ(e.allowed().rfind("(0, arctan(sin phi)] = (0, ", 0), 0u) << e.allowed();
        EXPECT_NEAR(std::stod(e.allowed().substr(27)), 18.88172123090687, 1e-12 * 18.9) << e.allowed();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
    p.chute.wall_friction_deg = 10;
    try {
        p.validate();
        FAIL() << "no error";
    } catch (const BadInput& e) {
        EXPECT_LT(std::string(e.what()).size(), 500u) << e.what();
        // The reason's computed numbers at six digits: no run of more than 6 digits in it.
        EXPECT_FALSE(std::regex_search(e.why(), std::regex("[0-9]{7}"))) << e.why();
    }
}
