// The chute's linear algebra and Newton iteration (solvers/src/problems/chute/ChuteNewton): solve_blocks against
// a dense LU (Eigen) on random bordered block-tridiagonal matrices; damped_newton on a nonlinear
// system with a known root, where it must converge quadratically, and from a start where full
// Newton steps diverge.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "../../solvers/src/problems/chute/ChuteNewton.hpp"
#include "granflow/base/Error.hpp"
#include "test_chute_blocks.hpp"

using namespace granflow;
using namespace granflow::solvers::chute;

namespace {

// `reach`: the border row also reaches the first unknowns of the last nodes (the
// Johnson-Jackson wall's s_{N-6..N}), solved by the affine back-substitution.
Blocks random_blocks(int n, std::mt19937& rng, bool reach = false) {
    std::uniform_real_distribution<double> u(-1, 1);
    Blocks J;
    J.node.resize(n);
    for (auto& b : J.node) {
        for (double* B : {b.L, b.D, b.U})
            for (int k = 0; k < 4; ++k) B[k] = u(rng);
        b.D[0] += 4, b.D[3] += 4;  // block diagonal dominance: elimination without pivoting is stable
        b.c[0] = u(rng), b.c[1] = u(rng);
    }
    J.border_S = u(rng), J.border_a = 3 + u(rng);
    if (reach)
        for (double& v : J.border_s) v = u(rng);
    return J;
}

}  // namespace

TEST(ChuteBlockSolve, MatchesADenseLU) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int n : {1, 2, 3, 7, 50, 400}) {
        for (int trial = 0; trial < 3; ++trial) {
            const Blocks J = random_blocks(n, rng, trial > 0);
            std::vector<double> rhs(2 * n + 1), x;
            for (double& r : rhs) r = u(rng);
            BlockWork w;
            solve_blocks(J, rhs, x, w);
            const Eigen::MatrixXd M = test::dense(J);
            const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(rhs.data(), 2 * n + 1);
            const Eigen::VectorXd ref = M.partialPivLu().solve(b);
            ASSERT_EQ(x.size(), rhs.size());
            const double scale = ref.cwiseAbs().maxCoeff();
            for (int i = 0; i < 2 * n + 1; ++i) EXPECT_NEAR(x[i], ref(i), 1e-12 * scale) << "n " << n << " i " << i;
        }
    }
}

TEST(ChuteBlockSolve, IgnoresTheBlocksOutsideTheMatrixAndReusesItsWorkspace) {
    // node[0].L and node[n-1].U have no place in the matrix; a workspace from a larger solve is reused.
    std::mt19937 rng(5);
    Blocks J = random_blocks(6, rng);
    const std::vector<double> rhs(13, 1.0);
    std::vector<double> x, y;
    BlockWork w;
    solve_blocks(random_blocks(20, rng), std::vector<double>(41, 1.0), y, w);
    solve_blocks(J, rhs, x, w);
    for (int k = 0; k < 4; ++k) J.node[0].L[k] = 1e300, J.node[5].U[k] = -1e300;
    solve_blocks(J, rhs, y, w);
    EXPECT_EQ(x, y);
}

TEST(ChuteBlockSolve, ASingularPivotIsAnError) {
    std::mt19937 rng(3);
    Blocks J = random_blocks(5, rng);
    const std::vector<double> rhs(11, 1.0);
    std::vector<double> x;
    BlockWork w;
    for (double& v : J.node[0].D) v = 0;
    try {
        solve_blocks(J, rhs, x, w);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("singular at node 0"), std::string::npos) << e.what();
    }
    J = random_blocks(5, rng);
    J.border_a = 0, J.border_S = 0;
    EXPECT_THROW(solve_blocks(J, rhs, x, w), Error);
}

namespace {

// R(X) = F(X) - F(X*) on n nodes, unknowns (p_i, q_i) and a border z, X* known:
//     F_p[i] = atan(p_i) + 0.1 p_{i-1} q_i + 0.1 sin(p_{i+1}) + 0.05 z p_i,
//     F_q[i] = q_i + 0.2 q_i^3 + 0.1 p_i q_{i-1} + 0.1 q_{i+1} + 0.05 z,
//     F_z    = q_{n-1} + z + 0.1 z^3.
// atan makes full Newton steps diverge from far starts (|p - p*| > 1.4).
class KnownRoot : public NewtonSystem {
public:
    explicit KnownRoot(int n) : n_(n), root_(2 * n + 1) {
        for (int i = 0; i < n; ++i) root_[i] = 0.3 * std::sin(i), root_[n + i] = 0.5 * std::cos(i);
        root_[2 * n] = 0.7;
        Blocks J;
        F(root_, target_, J);
    }
    const std::vector<double>& root() const { return root_; }
    int evaluations = 0;
    double domain = 1e300;  // evaluate throws where some |p_i - p*_i| exceeds it

    void evaluate(const std::vector<double>& X, std::vector<double>& R, Blocks& J) override {
        ++evaluations;
        for (int i = 0; i < n_; ++i)
            if (std::fabs(X[i] - root_[i]) > domain) throw Error("outside the domain");
        F(X, R, J);
        for (std::size_t k = 0; k < R.size(); ++k) R[k] -= target_[k];
    }
    double scaled_norm(const std::vector<double>& R, const std::vector<double>&) const override {
        double m = 0;
        for (double r : R) m = std::max(m, std::fabs(r));
        return m;
    }
    double relative_step(const std::vector<double>& dX, const std::vector<double>&) const override {
        return scaled_norm(dX, dX);
    }

    void F(const std::vector<double>& X, std::vector<double>& R, Blocks& J) const {
        const int n = n_;
        const double z = X[2 * n];
        auto p = [&](int i) { return X[i]; };
        auto q = [&](int i) { return X[n + i]; };
        R.assign(2 * n + 1, 0.0);
        J.node.assign(n, Blocks::Node{});
        for (int i = 0; i < n; ++i) {
            auto& B = J.node[i];
            R[i] = std::atan(p(i)) + 0.05 * z * p(i);
            R[n + i] = q(i) + 0.2 * q(i) * q(i) * q(i) + 0.05 * z;
            B.D[0] = 1 / (1 + p(i) * p(i)) + 0.05 * z, B.D[3] = 1 + 0.6 * q(i) * q(i);
            B.c[0] = 0.05 * p(i), B.c[1] = 0.05;
            if (i > 0) {
                R[i] += 0.1 * p(i - 1) * q(i);
                R[n + i] += 0.1 * p(i) * q(i - 1);
                B.D[1] = 0.1 * p(i - 1), B.L[0] = 0.1 * q(i);
                B.D[2] = 0.1 * q(i - 1), B.L[3] = 0.1 * p(i);
            }
            if (i + 1 < n) {
                R[i] += 0.1 * std::sin(p(i + 1));
                R[n + i] += 0.1 * q(i + 1);
                B.U[0] = 0.1 * std::cos(p(i + 1)), B.U[3] = 0.1;
            }
        }
        R[2 * n] = q(n - 1) + z + 0.1 * z * z * z;
        J.border_S = 1, J.border_a = 1 + 0.3 * z * z;
    }

private:
    int n_;
    std::vector<double> root_, target_;
};

double distance(const std::vector<double>& X, const std::vector<double>& Y) {
    double m = 0;
    for (std::size_t i = 0; i < X.size(); ++i) m = std::max(m, std::fabs(X[i] - Y[i]));
    return m;
}

}  // namespace

TEST(ChuteNewton, TheTestSystemsJacobianIsRight) {
    KnownRoot f(6);
    std::vector<double> X = f.root(), R;
    for (std::size_t i = 0; i < X.size(); ++i) X[i] += 0.1 * std::cos(3.0 * i);
    Blocks J;
    f.evaluate(X, R, J);
    const Eigen::MatrixXd F = test::central_differences(
        [&](const std::vector<double>& Z, std::vector<double>& Rz) { f.evaluate(Z, Rz, J); }, X,
        std::vector<double>(X.size(), 1e-6));
    f.evaluate(X, R, J);
    EXPECT_LT((F - test::dense(J)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(ChuteNewton, ConvergesQuadraticallyToAKnownRoot) {
    KnownRoot f(40);
    std::vector<double> X = f.root();
    for (std::size_t i = 0; i < X.size(); ++i) X[i] += 0.3 * std::sin(1.0 + i);
    const NewtonResult r = damped_newton(f, X);
    ASSERT_TRUE(r.converged);
    EXPECT_LT(distance(X, f.root()), 1e-14);
    EXPECT_LE(r.iterations, 7);
    EXPECT_FALSE(r.left_domain);
    ASSERT_EQ(r.history.size(), static_cast<std::size_t>(r.iterations) + 1);
    int quadratic = 0;
    for (std::size_t k = 0; k + 1 < r.history.size(); ++k) {
        if (r.history[k] > 0.1 || r.history[k + 1] < 1e-14) continue;
        EXPECT_LT(r.history[k + 1], 2 * r.history[k] * r.history[k]) << k;
        ++quadratic;
    }
    EXPECT_GE(quadratic, 2);
}

TEST(ChuteNewton, DampingRescuesAStartWhereFullStepsDiverge) {
    // p = p* + 3: Newton on atan overshoots. With full steps only the first step raises the
    // residual and the iteration stops unconverged; with halving it converges.
    KnownRoot f(10);
    std::vector<double> X0 = f.root();
    for (int i = 0; i < 10; ++i) X0[i] += 3;
    NewtonOptions full;
    full.max_halvings = 1;
    std::vector<double> X = X0;
    const NewtonResult undamped = damped_newton(f, X, full);
    EXPECT_FALSE(undamped.converged);
    EXPECT_EQ(X, X0);  // no step accepted: X is where it started
    X = X0;
    const NewtonResult damped = damped_newton(f, X);
    EXPECT_TRUE(damped.converged);
    EXPECT_LT(distance(X, f.root()), 1e-13);
}

TEST(ChuteNewton, TrialsOutsideTheDomainAreHalvedAndReported) {
    KnownRoot f(10);
    f.domain = 3.5;  // the full first step lands beyond it
    std::vector<double> X = f.root();
    for (int i = 0; i < 10; ++i) X[i] += 3;
    const NewtonResult r = damped_newton(f, X);
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(r.left_domain);
    EXPECT_LT(distance(X, f.root()), 1e-13);
}

TEST(ChuteNewton, StopsAtTheIterationLimitUnconverged) {
    KnownRoot f(10);
    std::vector<double> X = f.root();
    for (int i = 0; i < 10; ++i) X[i] += 3;
    NewtonOptions o;
    o.max_iterations = 2;
    const NewtonResult r = damped_newton(f, X, o);
    EXPECT_EQ(r.iterations, 2);
    EXPECT_FALSE(r.converged);
    EXPECT_GT(r.residual, o.accept);
}
