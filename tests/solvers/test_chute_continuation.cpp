// Where a chute solve starts (solvers/src/problems/chute/ChuteContinuation): the widened initial guess keeps the
// wall conditions' scaling, continuation in the half-width reaches wide channels and agrees with a
// direct solve from the crude start where both work, the coarse-start rules, and the error that
// names where the solution branch ends.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "../../solvers/src/problems/chute/ChuteContinuation.hpp"
#include "../../solvers/src/problems/chute/ChuteResidual.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"

using namespace granflow;
using namespace granflow::solvers;
using namespace granflow::solvers::chute;

namespace {

ChuteProblem problem(double b_over_d, double phi = 20) {
    ChuteProblem p;
    p.material.phi_deg = phi;
    p.coefficients = exact_coefficients(phi).value;
    p.chute.half_width_d = b_over_d;
    const double delta_max = std::atan(std::sin(phi * std::numbers::pi / 180)) * 180 / std::numbers::pi;
    if (phi != 20) p.chute.wall_friction_deg = 0.999 * delta_max;
    return p;
}

// Newton from the crude start on the solver's own mesh, with no continuation.
ChuteSolution direct(const ChuteProblem& p, int points, NewtonResult& r) {
    const Model m = p.closure_model();
    ChuteEquations eq(p, m, chute_grid(p, m, points));
    std::vector<double> X = eq.initial_guess(nullptr);
    r = damped_newton(eq, X);
    return eq.solution(X);
}

void expect_same(const ChuteSolution& x, const ChuteSolution& y, double tol, const std::string& what) {
    ASSERT_EQ(x.y.size(), y.y.size()) << what;
    EXPECT_NEAR(x.a, y.a, tol * y.a) << what;
    for (std::size_t i = 0; i < x.y.size(); ++i) {
        EXPECT_EQ(x.y[i], y.y[i]) << what;
        EXPECT_NEAR(x.s[i], y.s[i], tol * y.s.back()) << what << " node " << i;
        EXPECT_NEAR(x.S[i], y.S[i], tol * y.S.back()) << what << " node " << i;
        EXPECT_NEAR(x.u_minus_us[i], y.u_minus_us[i], tol * y.u_minus_us.front()) << what << " node " << i;
    }
}

}  // namespace

TEST(ChuteContinuation, WidenedGuessKeepsTheWallConditionsScaling) {
    // S(b) = a tan(delta) and T_w ~ a hold for the guess as for the solution it came from; the
    // profile keeps its distance from the wall.
    const ChuteProblem p = problem(16);
    const ChuteSolution x = solve_chute(p, 101);
    const double b = 40 * p.material.d, r = b / p.b();
    const ChuteSolution w = widen(x, b);
    ASSERT_EQ(w.y.size(), x.y.size());
    EXPECT_DOUBLE_EQ(w.a, r * x.a);
    EXPECT_DOUBLE_EQ(w.S.back(), r * x.S.back());
    EXPECT_DOUBLE_EQ(w.s.back() * w.s.back(), r * x.T.back());
    EXPECT_DOUBLE_EQ(w.y.back(), b);
    for (std::size_t i = 1; i < x.y.size(); ++i) EXPECT_NEAR(b - w.y[i], p.b() - x.y[i], 1e-15 * b);
    EXPECT_EQ(w.S.front(), 0.0);
    EXPECT_EQ(w.s.front(), 0.0);
    // A usable start: the solve at 40d from it takes few iterations.
    ChuteProblem q = p;
    q.chute.half_width_d = 40;
    EXPECT_LE(solve_chute(q, 101, &w).iterations, 6);
}

TEST(ChuteContinuation, MatchesADirectSolveWhereBothWork) {
    // Both end with Newton on the same mesh, so they must agree to the Newton tolerance: from
    // 20d to 2000d in the paper's case, and at phi = 90 deg close to where its branch ends (186d).
    struct Case {
        double b, phi;
    };
    for (const Case c : {Case{20, 20}, Case{60, 20}, Case{2000, 20}, Case{180, 90}}) {
        const ChuteProblem p = problem(c.b, c.phi);
        const std::string what = "b " + std::to_string(c.b) + " phi " + std::to_string(c.phi);
        NewtonResult r;
        const ChuteSolution d = direct(p, 201, r);
        ASSERT_TRUE(r.converged) << what;
        const ChuteSolution x = continue_in_width(p, 201);
        expect_same(x, d, 1e-10, what);
    }
}

TEST(ChuteContinuation, ReachesAWideChannel) {
    // b = 3000d (the paper's branch ends near 3965d on 201 points): the solution meets the wall
    // conditions (4.9)-(4.10), and solve_chute makes the same continuation by itself before its
    // own solve on the mesh it was asked for.
    const ChuteProblem p = problem(3000);
    const ChuteSolution c = continue_in_width(p, 201);
    EXPECT_DOUBLE_EQ(c.y.back(), p.b());
    const double tand = std::tan(p.chute.wall_friction_deg * std::numbers::pi / 180);
    EXPECT_NEAR(c.S.back(), c.a * tand, 1e-9 * c.a * tand);
    EXPECT_NEAR(c.nu.back(), p.chute.nu_wall, 1e-12);
    EXPECT_LT(c.residual, 1e-10);
    // (4.10): a = rho_bar g b / tan(delta), with rho_bar close to rho_s nu_c in so wide a channel.
    EXPECT_NEAR(c.a * tand / (p.material.rho_s * p.chute.g * p.b()), c.nu_mean, 1e-3 * c.nu_mean);
    EXPECT_GT(c.nu_mean, 0.889);
    expect_same(solve_chute(p, 201), c, 1e-10, "solve_chute");
}

TEST(ChuteContinuation, CoarseStartRules) {
    // Narrow and coarse: none; more than 401 points: a 201-point solve; wider than 64d:
    // continuation on at most 201 points.
    EXPECT_TRUE(coarse_start(problem(10), 401).y.empty());
    EXPECT_EQ(coarse_start(problem(10), 801).y.size(), 201u);
    EXPECT_EQ(coarse_start(problem(100), 101).y.size(), 101u);
    const ChuteSolution w = coarse_start(problem(100), 801);
    EXPECT_EQ(w.y.size(), 201u);
    EXPECT_DOUBLE_EQ(w.y.back(), problem(100).b());
    // solve_chute counts the coarse start's iterations with its own.
    const ChuteProblem p = problem(10);
    const ChuteSolution coarse = solve_chute(p, 201), fine = solve_chute(p, 801);
    EXPECT_EQ(fine.iterations, coarse.iterations + solve_chute(p, 801, &coarse).iterations);
}

TEST(ChuteContinuation, TheErrorNamesWhereTheBranchEnds) {
    // phi = 90 deg, delta -> 45 deg: the branch ends near b = 186d (docs/extremes.md).
    try {
        continue_in_width(problem(400, 90), 101);
        FAIL() << "solved";
    } catch (const NoConvergence& e) {
        const std::string m = e.what();
        const auto at = m.find("ending near b/d = ");
        ASSERT_NE(at, std::string::npos) << m;
        const double b_end = std::stod(m.substr(at + 18));
        EXPECT_GT(b_end, 180) << m;
        EXPECT_LT(b_end, 190) << m;
        EXPECT_NE(m.find("no steady solution at b/d = 400"), std::string::npos) << m;
    }
}
