// The chute's discrete equations (solvers/src/problems/chute/ChuteResidual): the analytic Jacobian in bordered
// block-tridiagonal form against central finite differences of the residual, for the constant
// and the kinetic closures, on uniform and graded meshes; Newton with it converges quadratically;
// and the residual vanishes on a solve.
#include <gtest/gtest.h>

#include <string>

#include <cmath>

#include "../../solvers/src/problems/chute/ChuteResidual.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "test_chute_blocks.hpp"

using namespace granflow;
using namespace granflow::solvers;
using namespace granflow::solvers::chute;

namespace {

// jj: the Johnson-Jackson wall (delta = 10 deg, phi' = 0.1, e_w = 0.9), whose border row reaches
// s_{N-6..N}; a0: the material's a0 given (nu_c follows from a).
ChuteProblem problem(double b_over_d, bool kinetic, bool full = false, bool jj = false, bool a0 = false) {
    ChuteProblem p;
    if (jj) {
        p.slip.law = WallSlip::Law::JohnsonJackson, p.slip.specularity = 0.1, p.slip.restitution = 0.9;
        p.chute.wall_friction_deg = 10;
    }
    if (a0) p.chute.closure = ChuteClosure::A0, p.material.a0 = 466.5235309440003;
    p.coefficients = exact_coefficients(20).value;
    p.chute.half_width_d = b_over_d;
    if (full) p.full_average = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE).slice(20);
    if (kinetic) {
        p.model.beta_mode = ModelOptions::Beta::Kinetic;
        p.model.conductivity_mode = ModelOptions::Conductivity::Kinetic;
        p.model.radial = ModelOptions::Radial::Jenkins;
    }
    return p;
}

struct Case {
    double b;
    bool kinetic, full = false, jj = false, a0 = false;
};

class ChuteJacobian : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(ChuteJacobian, MatchesCentralDifferencesOfTheResidual) {
    // At a state off the solution (a converged solve, perturbed smoothly, so every term of every
    // row is active): each entry of J against (R(X + h e_j) - R(X - h e_j))/(2h), inside the block
    // pattern and outside it (where the differences must vanish too).
    // The full average (b = 10d, the paper's wall 1e-4 of sin(phi) from yield): m spans 0 to 156
    // and the rows take h's differences as the deficit's.
    const auto [b, kinetic, full, jj, a0] = GetParam();
    const ChuteProblem p = problem(b, kinetic, full, jj, a0);
    const Model m = p.closure_model();
    const int points = 41;
    const ChuteSolution s = solve_chute(p, points);
    ChuteEquations eq(p, m, chute_grid(p, m, points));
    const int N = eq.intervals(), im = eq.im(), ia = eq.ia();
    std::vector<double> X(eq.size()), h(eq.size());
    for (int i = 0; i <= N; ++i) {
        const double t = s.y[i] / s.y.back();
        X[i] = s.s[i] * (1 + 0.05 * std::sin(3 * t));
        X[im + i] = s.m[i] * (1 - 0.03 * std::cos(2 * t));
        h[i] = 1e-6 * s.s.back(), h[im + i] = 1e-6 * s.m.back();
    }
    X[0] = 0.01 * s.s.back();  // off the centre condition, so the s_0 column is not degenerate
    X[ia] = 1.01 * s.a, h[ia] = 1e-6 * s.a;
    std::vector<double> R;
    Blocks J;
    eq.evaluate(X, R, J);
    const Eigen::MatrixXd A = test::dense(J);
    auto residual = [&](const std::vector<double>& Z, std::vector<double>& Rz) { eq.residual(Z, Rz, nullptr); };
    const Eigen::MatrixXd F = test::central_differences(residual, X, h);
    for (int i = 0; i < A.rows(); ++i) {
        const double scale = A.row(i).cwiseAbs().maxCoeff();
        for (int j = 0; j < A.cols(); ++j) {
            EXPECT_NEAR(F(i, j), A(i, j), 1e-6 * scale)
                << "row " << i << " column " << j << " b " << b << " kinetic " << kinetic << " full " << full;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Chute, ChuteJacobian,
                         ::testing::Values(Case{10, false}, Case{10, true}, Case{40, false}, Case{40, true},
                                           Case{10, false, true}, Case{10, true, true}, Case{10, false, false, true},
                                           Case{10, true, false, true}, Case{10, true, true, true},
                                           Case{20, false, false, false, true}, Case{20, true, false, true, true}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                             return "b" + std::to_string(static_cast<int>(i.param.b)) + "d_" +
                                    (i.param.kinetic ? "kinetic" : "constant") + (i.param.full ? "_full" : "") +
                                    (i.param.jj ? "_jj" : "") + (i.param.a0 ? "_a0" : "");
                         });

TEST(ChuteResidual, NewtonWithTheJacobianConvergesQuadratically) {
    // From the crude start: once the residual is small, each iteration squares it (a wrong
    // Jacobian entry would show as linear convergence). The scaled max-norm mixes rows of
    // different sizes, so the constant is not 1: up to about 60 here, and 1 in the last step.
    for (bool kinetic : {false, true}) {
        const ChuteProblem p = problem(10, kinetic);
        const Model m = p.closure_model();
        ChuteEquations eq(p, m, chute_grid(p, m, 101));
        std::vector<double> X = eq.initial_guess(nullptr);
        const NewtonResult r = damped_newton(eq, X);
        ASSERT_TRUE(r.converged);
        int quadratic = 0;
        for (std::size_t k = 0; k + 1 < r.history.size(); ++k) {
            if (r.history[k] > 1e-2 || r.history[k] < 1e-12) continue;
            EXPECT_LT(r.history[k + 1], 100 * r.history[k] * r.history[k]) << "iteration " << k << " kinetic " << kinetic;
            ++quadratic;
        }
        EXPECT_GE(quadratic, 2) << kinetic;
        EXPECT_LE(r.iterations, 4) << kinetic;
    }
}

TEST(ChuteResidual, VanishesOnASolveAndStatesTheWallConditions) {
    const ChuteProblem p = problem(20, false);
    const Model m = p.closure_model();
    const ChuteSolution s = solve_chute(p, 101);
    ChuteEquations eq(p, m, chute_grid(p, m, 101));
    std::vector<double> X(eq.size()), R;
    for (int i = 0; i <= eq.intervals(); ++i) X[i] = s.s[i], X[eq.im() + i] = s.m[i];
    X[eq.ia()] = s.a;
    eq.residual(X, R, nullptr);
    EXPECT_LT(eq.scaled_norm(R, X), 1e-10);
    // The wall: a(nu_w, T_w) = a at a0 = a/L_c (4.9), by the closures (2.43)-(2.47).
    double ds, unused;
    const double sw = eq.s_wall(s.a, ds), Tw = sw * sw;
    EXPECT_NEAR(m.a_v(p.chute.nu_wall, s.a0) + m.a_T(p.chute.nu_wall, Tw), s.a, 1e-12 * s.a);
    const double sp = eq.s_wall(1.001 * s.a, unused), sm = eq.s_wall(0.999 * s.a, unused);
    EXPECT_NEAR(ds, (sp - sm) / (0.002 * s.a), 1e-6 * ds);
    // The profiles from the equations' state reproduce the solve.
    const ChuteSolution t = eq.solution(X);
    for (std::size_t i = 0; i < s.y.size(); ++i) {
        EXPECT_DOUBLE_EQ(t.u_minus_us[i], s.u_minus_us[i]);
        EXPECT_NEAR(t.nu[i], s.nu[i], 1e-14);
    }
}
