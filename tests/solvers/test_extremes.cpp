// The solvers at the extremes (issue 7): phi in {0.01, 0.1, 1, 45, 89.99, 90} deg, nu_w -> nu0+,
// nu_w -> nu_c- and nu_c -> nu_inf- to within 1e-6, b from 1d to 2000d, d and rho_s over six orders of magnitude,
// shear rates from 1e-6 to 1e4 1/s. Nothing may be NaN; each result is checked against an
// independent truth: (3.2) and (3.5) in closed form for simple shear, the wall conditions
// (4.9)-(4.10) and the exact scaling laws of the chute (a ~ rho_s d, T ~ d, u ~ d^1/2 at fixed
// b/d); where the model has no solution, the error says so. docs/extremes.md has the table.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/closures/Closures.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"
#include "granflow/app/Shear.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

const double kPhi[] = {0.01, 0.1, 1.0, 45.0, 89.99, 90.0};

double max_wall_friction_deg(double phi) {
    return std::atan(std::sin(phi * std::numbers::pi / 180)) * 180 / std::numbers::pi;
}

ChuteProblem chute(double phi = 20, double b = 10) {
    ChuteProblem p;
    p.material.phi_deg = phi;
    p.coefficients = exact_coefficients(phi).value;
    p.chute.half_width_d = b;
    if (phi != 20) p.chute.wall_friction_deg = 0.999 * max_wall_friction_deg(phi);
    return p;
}

// Finite everywhere, nu in [nu0, nu_c], T >= 0, u monotone from the wall, and the wall conditions
// (4.9)-(4.10) S(b) = a tan(delta), nu(b) = nu_w, s(b)^2 = T_w, with u(b) = u_s.
void expect_physical(const ChuteProblem& p, const ChuteRun& r, const std::string& what) {
    const auto& s = r.solution;
    for (std::size_t i = 0; i < s.y.size(); ++i) {
        ASSERT_TRUE(std::isfinite(s.u_minus_us[i]) && std::isfinite(s.T[i]) && std::isfinite(s.nu[i])) << what;
        EXPECT_GE(s.nu[i], p.material.nu0) << what;
        EXPECT_LE(s.nu[i], p.chute.nu_center + 1e-9) << what;
        EXPECT_GE(s.T[i], 0) << what;
        // Monotone, to a thousandth of the run's accuracy: the sixth-order (Romberg) correction,
        // interpolated to every other node, leaves rises of 2e-12 of u_c in the 2000d plug
        // (estimate 4.3e-9), where successive nodes of u differ by less than that.
        if (i > 0) {
            EXPECT_LE(s.u_minus_us[i],
                      s.u_minus_us[i - 1] + std::max(1e-12, 1e-3 * r.error_estimate) * std::fabs(s.u_minus_us.front()))
                << what;
        }
    }
    const double tand = std::tan(p.chute.wall_friction_deg * std::numbers::pi / 180);
    EXPECT_NEAR(s.S.back(), s.a * tand, 1e-6 * s.a * tand) << what;
    EXPECT_EQ(s.nu.back(), p.chute.nu_wall) << what;
    EXPECT_EQ(s.u_minus_us.back(), 0.0) << what;
    EXPECT_LE(r.error_estimate, 1e-6) << what;
}

}  // namespace

TEST(ExtremesShear, ClosedFormsAtEveryAngleRateSizeAndDensity) {
    // (3.2): T = A d^2 (du/dy)^2/(beta^2 D) and (3.5): |sigma_xy|/a = (AD)^1/2, written out here.
    for (double phi : kPhi)
        for (double d : {1e-6, 1e-3, 1.0})
            for (double rho : {1.0, 1e3, 1e6}) {
                Material m;
                m.phi_deg = phi, m.d = d, m.rho_s = rho, m.a0 = 10;
                const Closures c(m, ModelOptions{}, CoefficientSource::exact());
                const double A = c.coefficients().A, D = c.coefficients().D;
                std::vector<double> nu, rate;
                for (double x : {m.nu0, 0.85, m.nu_inf - 1e-6})
                    for (double g : {1e-6, 1e-2, 1.0, 1e4}) nu.push_back(x), rate.push_back(g);
                const auto st = solve_simple_shear(c, nu, rate);
                for (std::size_t i = 0; i < st.size(); ++i) {
                    const double T = A * d * d * rate[i] * rate[i] / (0.0625 * D);
                    EXPECT_TRUE(std::isfinite(st[i].shear_stress) && std::isfinite(st[i].a));
                    EXPECT_NEAR(st[i].T / T, 1.0, 1e-13) << phi << " " << d << " " << rho << " " << rate[i];
                    EXPECT_NEAR(st[i].stress_ratio, std::sqrt(A * D), 1e-13 * std::sqrt(A * D));
                }
            }
}

TEST(ExtremesChute, EveryExtremeAngle) {
    // First order: below phi = 18.414 deg its simple-shear ratio (AD)^1/2 exceeds sin(phi), so no
    // wall friction is admissible (docs/chute.md), which is phi's doing: the BadInput names
    // material.phi_deg (issue 25 §8), with the wall friction one no value of could fix. Above,
    // every angle solves.
    for (double phi : kPhi) {
        const ChuteProblem p = chute(phi);
        if (phi < 18.414) {
            try {
                p.validate();
                ADD_FAILURE() << "phi " << phi << " accepted";
            } catch (const BadInput& e) {
                EXPECT_EQ(e.key(), "material.phi_deg") << e.what();
                EXPECT_GT(std::sqrt(p.coefficients.A * p.coefficients.D), std::sin(phi * std::numbers::pi / 180));
            }
            continue;
        }
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
        expect_physical(p, r, "phi " + std::to_string(phi));
    }
}

TEST(ExtremesChute, FirstOrderAdmitsAWallOnlyAbovePhi18_414) {
    // (AD)^1/2 = sin(phi) at phi_c = 18.4143 deg (bisection on the exact coefficients, written
    // out here): just above, the window (arctan (AD)^1/2, arctan sin(phi)] is open and solves.
    auto gap = [](double phi) {
        const auto c = exact_coefficients(phi).value;
        return std::sqrt(c.A * c.D) - std::sin(phi * std::numbers::pi / 180);
    };
    EXPECT_GT(gap(18.4142), 0);
    EXPECT_LT(gap(18.4144), 0);
    ChuteProblem p = chute(18.42);
    const auto r = p.delta_range();
    EXPECT_LT(r.lower_deg, r.upper_deg);
    EXPECT_FALSE(r.upper_open);
    p.chute.wall_friction_deg = r.upper_deg;
    expect_physical(p, solve_chute_to_tolerance(p, 1e-8), "phi 18.42");
    EXPECT_THROW(chute(18.41).validate(), BadInput);
}

TEST(ExtremesChute, TheFullAverageAtTheEndsOfItsTable) {
    // phi = 0.5 and 90 deg, delta 0.999 of arctan(sin phi): the wall at 1e-3 of yield. At 0.5 deg
    // the branch ends near b = 1.09 d (continuation in b finds it and says so).
    const FullAverageTable t = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE);
    ChuteProblem wide = chute(0.5, 2);
    wide.full_average = t.slice(0.5);
    try {
        solve_chute_to_tolerance(wide, 1e-8);
        ADD_FAILURE() << "phi = 0.5 deg, b = 2d solved";
    } catch (const NoConvergence& e) {
        EXPECT_NE(std::string(e.what()).find("the solution branch ending near b/d = 1.0"), std::string::npos) << e.what();
    }
    for (double phi : {0.5, 90.0}) {
        ChuteProblem p = chute(phi, 1);
        p.full_average = t.slice(phi);
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
        expect_physical(p, r, "full, phi " + std::to_string(phi));
        // S/a = H_xy(m) at the wall: m there from the table's own inverse.
        const double tand = std::tan(p.chute.wall_friction_deg * std::numbers::pi / 180);
        const double m_w = t.m_of_deficit(phi, std::sin(phi * std::numbers::pi / 180) - tand);
        EXPECT_NEAR(r.solution.m.back() / m_w, 1.0, 1e-6) << phi;
    }
}

TEST(ExtremesChute, WidthsFromOneToTwoThousandDiameters) {
    for (double b : {1.0, 2.0, 10.0, 100.0, 1000.0, 2000.0}) {
        const ChuteProblem p = chute(20, b);
        const ChuteRun r = solve_chute_to_tolerance(p, 1e-8);
        expect_physical(p, r, "b " + std::to_string(b));
    }
}

TEST(ExtremesChute, SolidsFractionsWithinOneMillionthOfTheirLimits) {
    for (double b : {2.0, 10.0, 100.0, 1000.0}) {
        ChuteProblem p = chute(20, b);
        p.chute.nu_wall = p.material.nu0 + 1e-6;
        expect_physical(p, solve_chute_to_tolerance(p, 1e-8), "nu_w -> nu0, b " + std::to_string(b));
        p = chute(20, b);
        p.chute.nu_center = p.material.nu_inf - 1e-6;
        expect_physical(p, solve_chute_to_tolerance(p, 1e-8), "nu_c -> nu_inf, b " + std::to_string(b));
        p = chute(20, b);
        p.chute.nu_wall = p.chute.nu_center - 1e-6;  // nearly uniform: T_w, and with it u, nearly vanish
        expect_physical(p, solve_chute_to_tolerance(p, 1e-8), "nu_w -> nu_c, b " + std::to_string(b));
    }
}

TEST(ExtremesChute, ScalingLawsOverSixOrdersOfDiameterAndDensity) {
    // At fixed b/d the equations are invariant under y = d Y, a = rho_s g d a', T = g d T':
    // a/(rho_s d), T/d and u/d^1/2 do not depend on d or rho_s. A check of the whole solve.
    const ChuteSolution ref = solve_chute_to_tolerance(chute(), 1e-10).solution;
    const double d0 = 0.005, rho0 = 1000;
    for (double d : {1e-6, 1e-4, 1e-2, 1.0})
        for (double rho : {1.0, 1e3, 1e6}) {
            ChuteProblem p = chute();
            p.material.d = d, p.material.rho_s = rho;
            const ChuteRun r = solve_chute_to_tolerance(p, 1e-10);
            expect_physical(p, r, "d " + std::to_string(d) + " rho " + std::to_string(rho));
            const auto& s = r.solution;
            EXPECT_NEAR(s.a / (rho * d) / (ref.a / (rho0 * d0)), 1.0, 1e-9) << d << " " << rho;
            EXPECT_NEAR(s.T_wall / d / (ref.T_wall / d0), 1.0, 1e-9) << d << " " << rho;
            EXPECT_NEAR(s.u_minus_us.front() / std::sqrt(d) / (ref.u_minus_us.front() / std::sqrt(d0)), 1.0, 1e-9)
                << d << " " << rho;
        }
}

TEST(ExtremesChute, WhereTheModelHasNoSolutionTheErrorSaysWhy) {
    // Shear heating near the wall lifts T above T_w inside the layer; wide enough, nu would have
    // to fall below nu0 there. Found: phi = 90 deg, delta -> 45 deg stops near b = 190d;
    // nu_w = nu0 + 1e-6 at phi = 20 deg stops between 1200d and 1400d.
    ChuteProblem p = chute(90, 400);
    EXPECT_NO_THROW(solve_chute_to_tolerance(chute(90, 180), 1e-8));
    for (const ChuteProblem& q : {p, [] {
             ChuteProblem x = chute(20, 2000);
             x.chute.nu_wall = x.material.nu0 + 1e-6;
             return x;
         }()}) {
        try {
            solve_chute_to_tolerance(q, 1e-8);
            ADD_FAILURE() << "b/d = " << q.chute.half_width_d << " solved";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("no steady solution at b/d = "), std::string::npos)
                << q.chute.half_width_d << ": " << e.what();
        }
    }
}
