// Adaptive cubature of the Gaussian average (2.32): against the exact Carlson reduction, closed
// forms, the small-phi asymptote and the Euler identity D = 2B + 2A_n + 4A; its error estimate
// must bound the true error at every requested tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_forms.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/FrictionAngle.hpp"
#include "granflow/averaging/GaussianAverage.hpp"

using namespace granflow;
using namespace granflow::tablegen;

namespace {

CoefficientEstimate cubature(double phi, double tol, CubatureScheme scheme = CubatureScheme::SphereBulkGraded,
                             CubatureAlgorithm alg = CubatureAlgorithm::P) {
    EstimateOptions o;
    o.cubature.rel_tol = tol;
    o.cubature.scheme = scheme;
    o.cubature.algorithm = alg;
    return estimate(std::span<const double>(&phi, 1), Method::Cubature, o).front();
}

CoefficientEstimate exact(double phi) { return estimate(std::span<const double>(&phi, 1), Method::Exact).front(); }

void expect_bounded(const CoefficientEstimate& c, const CoefficientEstimate& e, const char* what) {
    auto check = [&](double cv, double ce, double ev, double ee, const char* name) {
        EXPECT_LE(std::fabs(cv - ev), ce + ee) << what << " " << name << " at phi = " << c.phi_deg << ": cubature "
                                               << cv << " +- " << ce << ", exact " << ev;
    };
    check(c.value.A, c.error.A, e.value.A, e.error.A, "A");
    check(c.value.A_normal, c.error.A_normal, e.value.A_normal, e.error.A_normal, "A_normal");
    check(c.value.B, c.error.B, e.value.B, e.error.B, "B");
    check(c.value.D, c.error.D, e.value.D, e.error.D, "D");
    for (std::size_t k = 0; k < 9; ++k)
        check(c.jacobian[k], c.jacobian_error[k], e.jacobian[k], e.jacobian_error[k], "jacobian");
}

}  // namespace

class CubatureTolerance : public ::testing::TestWithParam<double> {};

TEST_P(CubatureTolerance, ErrorEstimateBoundsTheTrueErrorOverTheWholeRange) {
    const double tol = GetParam();
    for (double phi : {0.01, 0.1, 0.5, 1.0, 5.0, 20.0, 25.0, 45.0, 70.0, 89.0, 89.99, 90.0}) {
        const auto c = cubature(phi, tol), e = exact(phi);
        EXPECT_TRUE(c.converged) << "phi = " << phi;
        expect_bounded(c, e, "default scheme");
        // The request is honoured: relative estimate within the tolerance plus the rounding bound.
        for (double r : {c.error.A / c.value.A, c.error.A_normal / c.value.A_normal, c.error.B / c.value.B,
                         c.error.D / c.value.D})
            EXPECT_LE(r, tol + 1e-12) << "phi = " << phi;
    }
}
INSTANTIATE_TEST_SUITE_P(Tolerances, CubatureTolerance, ::testing::Values(1e-6, 1e-9, 1e-12));

TEST(Cubature, EverySchemeAgreesWithExactWithinItsEstimate) {
    const auto e = exact(20.0);
    expect_bounded(cubature(20.0, 1e-9, CubatureScheme::SphereShearAxis), e, "sphere-shear-axis");
    expect_bounded(cubature(20.0, 1e-9, CubatureScheme::SphereBulkAxis), e, "sphere-bulk-axis");
    expect_bounded(cubature(20.0, 1e-9, CubatureScheme::SphereBulkGraded, CubatureAlgorithm::H), e, "graded, h");
    expect_bounded(cubature(20.0, 1e-5, CubatureScheme::R3, CubatureAlgorithm::H), e, "r3");
}

TEST(Cubature, ClosedFormsAtNinetyAndFortyFiveDegrees) {
    const auto c90 = cubature(90.0, 1e-12);
    const Coefficients k = test::closed_form_90();
    EXPECT_NEAR(c90.value.A, k.A, c90.error.A + 1e-16);
    EXPECT_NEAR(c90.value.A_normal, k.A_normal, c90.error.A_normal + 1e-16);
    EXPECT_NEAR(c90.value.B, k.B, c90.error.B + 1e-16);
    EXPECT_NEAR(c90.value.D, k.D, c90.error.D + 1e-16);
    const auto c45 = cubature(45.0, 1e-12);
    EXPECT_NEAR(c45.value.B, test::closed_form_45_B(), c45.error.B + 1e-16);
    EXPECT_NEAR(c45.value.A, 0.5 * test::closed_form_45_B(), c45.error.A + 1e-16);
}

TEST(Cubature, SmallPhiAsymptote) {
    // A ~ sin^2(phi) (ln(1/sin phi) + ln 4 + C)/sqrt(pi): at 0.01 deg the remainder is ~5e-8 relative.
    const auto c = cubature(0.01, 1e-12);
    const double s = std::sqrt(sin2_phi(0.01));
    EXPECT_NEAR(c.value.A / (s * s) / test::small_phi_A_over_s2(s), 1.0, 1e-7);
    // The leading constant alone (NOTES 7): A / (phi^2 ln(1/phi)) -> 1/sqrt(pi), slowly.
    const double phi = 0.01 * std::numbers::pi / 180;
    EXPECT_NEAR(c.value.A / (phi * phi * std::log(1 / phi)) * std::sqrt(std::numbers::pi), 1.0, 0.02);
}

TEST(Cubature, DissipationEqualsTheSumOfTheModes) {
    // Euler: <sigma'_ij e'_ij> = a eps <Delta>, and in the modes <Delta> = 2B + 2A_n + 4A. The
    // cubature integrates D from its definition (2.39), independently of the three modes.
    for (double phi : {0.01, 1.0, 20.0, 60.0, 90.0}) {
        const auto c = cubature(phi, 1e-12);
        const double modes = 2 * c.value.B + 2 * c.value.A_normal + 4 * c.value.A;
        EXPECT_NEAR(c.value.D, modes, c.error.D + 2 * c.error.B + 2 * c.error.A_normal + 4 * c.error.A);
    }
}

TEST(Cubature, JacobianHasTheSymmetriesOfTheGaussian) {
    for (double phi : {0.5, 20.0, 89.0}) {
        const auto c = cubature(phi, 1e-10);
        const auto& J = c.jacobian;
        const auto& E = c.jacobian_error;
        EXPECT_NEAR(J[jidx(0, 0)], J[jidx(1, 1)], E[jidx(0, 0)] + E[jidx(1, 1)]);  // xx <-> yy
        EXPECT_NEAR(J[jidx(0, 1)], J[jidx(1, 0)], E[jidx(0, 1)] + E[jidx(1, 0)]);
        for (auto k : {jidx(0, 2), jidx(1, 2), jidx(2, 0), jidx(2, 1)}) EXPECT_LE(std::fabs(J[k]), E[k]);
        // The modes: 2 A = J_xy,xy, A_n = (J_xx,xx - J_xx,yy)/2, B = (J_xx,xx + J_xx,yy)/2.
        EXPECT_NEAR(J[jidx(2, 2)], 2 * c.value.A, E[jidx(2, 2)] + 2 * c.error.A);
        EXPECT_NEAR(0.5 * (J[0] + J[1]), c.value.B, 0.5 * (E[0] + E[1]) + c.error.B);
    }
}

TEST(Cubature, TheShearAndPureShearModesDiffer) {
    // NOTES 4: independent Gaussians in (e_xx, e_yy, e_xy) make the response anisotropic.
    const auto c = cubature(20.0, 1e-10);
    EXPECT_GT((c.value.A_normal - c.value.A) / c.value.A, 0.1);
    const auto c90 = cubature(90.0, 1e-10);
    EXPECT_GT((c90.value.A_normal - c90.value.A) / c90.value.A, 0.1);
}

TEST(Cubature, BatchIsOrderedAndIndependentOfThreads) {
    const std::vector<double> phi = {90.0, 0.3, 20.0, 7.0, 45.0};
    EstimateOptions o;
    o.cubature.rel_tol = 1e-8;
    const auto one = estimate(phi, Method::Cubature, o);
    o.threads = 2;
    const auto two = estimate(phi, Method::Cubature, o);
    for (std::size_t i = 0; i < phi.size(); ++i) {
        EXPECT_EQ(one[i].phi_deg, phi[i]);
        EXPECT_EQ(one[i].value.A, two[i].value.A);
        EXPECT_EQ(one[i].evaluations, two[i].evaluations);
    }
}

TEST(Cubature, RefusesBadOptions) {
    EstimateOptions o;
    const double phi = 20;
    o.cubature.rel_tol = 1e-13;
    try {
        estimate(std::span<const double>(&phi, 1), Method::Cubature, o);
        FAIL() << "rel_tol 1e-13 accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("rel_tol = 1e-13 is outside the allowed range [1e-12, 0.1]"),
                  std::string::npos)
            << e.what();
    }
    o.cubature.rel_tol = 1e-6;
    o.cubature.scheme = CubatureScheme::R3;
    EXPECT_THROW(estimate(std::span<const double>(&phi, 1), Method::Cubature, o), Error);
}

TEST(Cubature, RefusesAnglesOutsideTheRange) {
    for (double phi : {0.0, -1.0, 0.005, 90.0000001, 180.0, double(NAN), double(INFINITY)}) {
        try {
            estimate(std::span<const double>(&phi, 1), Method::Cubature);
            FAIL() << "phi = " << phi << " accepted";
        } catch (const Error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("phi_deg = "), std::string::npos) << m;
            EXPECT_NE(m.find("[0.01, 90]"), std::string::npos) << m;
        }
    }
}
