// The exact Carlson reduction: closed forms at 90 and 45 deg, the small-phi asymptote, and
// D against the independent R_G formula (DLMF 19.21.10), D = 2 sqrt(2/pi) R_G(lam).
#include <gtest/gtest.h>
#include <gsl/gsl_sf_ellint.h>

#include <cmath>
#include <numbers>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/model/FrictionAngle.hpp"

using namespace granflow;

namespace {
// 2 R_G(x,y,z) = z R_F - (x - z)(y - z) R_D(x,y,z)/3 + sqrt(x y / z), DLMF 19.21.10, with z the
// middle argument so that nothing cancels.
double carlson_RG(double x, double y, double z) {
    double v[3] = {x, y, z};
    std::sort(v, v + 3);
    const double a = v[0], c = v[1], b = v[2];
    return 0.5 * (c * gsl_sf_ellint_RF(a, b, c, GSL_PREC_DOUBLE) -
                  (a - c) * (b - c) * gsl_sf_ellint_RD(a, b, c, GSL_PREC_DOUBLE) / 3.0 + std::sqrt(a * b / c));
}
}  // namespace

TEST(ExactCoefficients, ClosedFormAtNinetyDegrees) {
    const auto e = exact_coefficients(90.0);
    const double r = std::sqrt(std::numbers::pi), s = std::sqrt(2.0), h = std::asinh(1.0);
    EXPECT_NEAR(e.value.A, (s - h) / r, 2e-16);
    EXPECT_NEAR(e.value.B, (1.5 * h - 0.5 * s) / r, 2e-16);
    EXPECT_NEAR(e.value.A_normal, e.value.B, 2e-16);
    EXPECT_NEAR(e.value.D, 2 * (s + h) / r, 1e-15);
    EXPECT_EQ(e.evaluations, 3u);
}

TEST(ExactCoefficients, ClosedFormAtFortyFiveDegrees) {
    const auto e = exact_coefficients(45.0);
    EXPECT_NEAR(e.value.B, 1 / std::sqrt(2 * std::numbers::pi), 2e-16);
    EXPECT_NEAR(e.value.A, e.value.B / 2, 2e-16);
    EXPECT_NEAR(e.value.zeta_over_mu(), 2.0, 1e-15);
}

TEST(ExactCoefficients, DissipationMatchesCarlsonRG) {
    for (double phi : {0.01, 0.1, 1.0, 10.0, 30.0, 45.0, 60.0, 89.9, 90.0}) {
        const double s2 = sin2_phi(phi);
        const double D = 2 * std::sqrt(2 / std::numbers::pi) * carlson_RG(2.0, 2 * s2, 4 * s2);
        const auto e = exact_coefficients(phi);
        EXPECT_NEAR(e.value.D, D, 1e-14 * D) << "phi = " << phi;
        EXPECT_LE(std::fabs(e.value.D - D), e.error.D + 4e-16 * D) << "phi = " << phi;
    }
}

TEST(ExactCoefficients, LeadingSmallPhiBehaviour) {
    // A/sin^2 phi - ln(1/sin phi)/sqrt(pi) tends to a constant: its change between 0.01 and 0.02 deg
    // is O(sin^2 phi ln) ~ 1e-7, while each term is ~5.
    auto g = [](double phi) {
        const double s = std::sqrt(sin2_phi(phi));
        return exact_coefficients(phi).value.A / (s * s) - std::log(1 / s) / std::sqrt(std::numbers::pi);
    };
    EXPECT_NEAR(g(0.01), g(0.02), 1e-6);
    // B -> 1/sqrt(pi) and D -> 2/sqrt(pi): the bulk mode alone, Delta -> sqrt(2)|w_1|.
    const auto e = exact_coefficients(0.01);
    EXPECT_NEAR(e.value.B, 1 / std::sqrt(std::numbers::pi), 1e-6);
    EXPECT_NEAR(e.value.D, 2 / std::sqrt(std::numbers::pi), 1e-6);
}

TEST(ExactCoefficients, BatchMatchesScalarAndRefusesBadAngles) {
    const std::vector<double> phi = {1.0, 20.0, 90.0};
    std::vector<ExactEstimate> out(3);
    exact_coefficients(phi, out);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(out[i].value.A, exact_coefficients(phi[i]).value.A);
    std::vector<ExactEstimate> wrong(2);
    EXPECT_THROW(exact_coefficients(phi, wrong), Error);
    for (double bad : {0.0, double(NAN), 90.5}) {
        try {
            exact_coefficients(bad);
            ADD_FAILURE() << "accepted phi_deg = " << bad;
        } catch (const BadInput& e) {
            EXPECT_EQ(e.key(), "phi_deg");
            EXPECT_EQ(e.allowed(), "[0.01, 90] deg");
        }
    }
}
