// The coefficient methods at the extremes of the friction angle (issue 7): phi in {0.01, 0.1, 1,
// 45, 89.99, 90} deg through exact, cubature, Monte Carlo, Sobol and the shipped table. Nothing
// may be NaN; each method agrees with the exact reduction within its own error; and the exact
// values meet what is known at the ends: the closed forms at 45 and 90 deg, the symmetry of sin
// about 90 deg (so A(89.99) - A(90) = O(1e-8)), and A ~ phi^2 ln(1/phi)/sqrt(pi) as phi -> 0.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/tables/CoefficientTable.hpp"
#include "granflow/averaging/GaussianAverage.hpp"

using namespace granflow;
using namespace granflow::tablegen;

namespace {

const double kPhi[] = {0.01, 0.1, 1.0, 45.0, 89.99, 90.0};

CoefficientEstimate one(double phi, Method m, const EstimateOptions& o = {}) {
    return estimate(std::span<const double>(&phi, 1), m, o).front();
}

void expect_finite_positive(const Coefficients& c, const std::string& what) {
    for (double v : {c.A, c.A_normal, c.B, c.D}) {
        EXPECT_TRUE(std::isfinite(v)) << what;
        EXPECT_GT(v, 0) << what;
    }
}

// |x - exact| <= k * err, per coefficient.
void expect_within(const CoefficientEstimate& r, const Coefficients& exact, double k, const std::string& what) {
    EXPECT_LE(std::fabs(r.value.A - exact.A), k * r.error.A) << what << " A";
    EXPECT_LE(std::fabs(r.value.A_normal - exact.A_normal), k * r.error.A_normal) << what << " A_normal";
    EXPECT_LE(std::fabs(r.value.B - exact.B), k * r.error.B) << what << " B";
    EXPECT_LE(std::fabs(r.value.D - exact.D), k * r.error.D) << what << " D";
}

}  // namespace

TEST(Extremes, EveryCoefficientMethodAtEveryExtremeAngle) {
    EstimateOptions cub;
    cub.cubature.rel_tol = 1e-10;
    EstimateOptions mc;
    mc.montecarlo.samples = 100000;
    EstimateOptions sob;
    sob.montecarlo.samples = 1 << 16;
    for (double phi : kPhi) {
        const std::string at = "phi = " + std::to_string(phi);
        const CoefficientEstimate e = one(phi, Method::Exact);
        expect_finite_positive(e.value, at + " exact");
        const CoefficientEstimate c = one(phi, Method::Cubature, cub);
        EXPECT_TRUE(c.converged) << at;
        expect_finite_positive(c.value, at + " cubature");
        expect_within(c, e.value, 1.0, at + " cubature");  // the estimate bounds the error
        const CoefficientEstimate m = one(phi, Method::MonteCarlo, mc);
        expect_finite_positive(m.value, at + " Monte Carlo");
        expect_within(m, e.value, 5.0, at + " Monte Carlo");  // 5 sigma: 1 in 1.7e6 by chance
        const CoefficientEstimate s = one(phi, Method::Sobol, sob);
        expect_finite_positive(s.value, at + " Sobol");
        expect_within(s, e.value, 5.0, at + " Sobol");
    }
}

TEST(Extremes, TheShippedTableAtEveryExtremeAngle) {
    const auto t = CoefficientTable::load(GRANFLOW_DEFAULT_TABLE);
    for (double phi : kPhi) {
        Coefficients v;
        t.evaluate(std::span<const double>(&phi, 1), std::span<Coefficients>(&v, 1));
        const Coefficients err = t.error_estimate(phi), e = one(phi, Method::Exact).value;
        expect_finite_positive(v, "table");
        // The table's own estimate (cubature bound + interpolation estimate) covers its error.
        EXPECT_LE(std::fabs(v.A - e.A), err.A) << phi;
        EXPECT_LE(std::fabs(v.B - e.B), err.B) << phi;
        EXPECT_LE(std::fabs(v.D - e.D), err.D) << phi;
        EXPECT_LT(std::fabs(v.A / e.A - 1), 1e-11) << phi;
    }
}

TEST(Extremes, ExactValuesMeetTheKnownEnds) {
    const Coefficients c90 = one(90, Method::Exact).value, c8999 = one(89.99, Method::Exact).value;
    const double s1 = std::asinh(1.0), rp = std::sqrt(std::numbers::pi);
    EXPECT_NEAR(c90.A, (std::sqrt(2.0) - s1) / rp, 1e-15);
    EXPECT_NEAR(c90.D, 2 * (std::sqrt(2.0) + s1) / rp, 1e-14);
    // sin(90 - x) = sin(90 + x): the coefficients are even about 90 deg, so the change over
    // 0.01 deg is second order, (1.745e-4)^2 ~ 3e-8 relative, not first.
    for (auto [a, b] : {std::pair{c8999.A, c90.A}, {c8999.B, c90.B}, {c8999.D, c90.D}})
        EXPECT_LT(std::fabs(a / b - 1), 1e-7);
    EXPECT_NEAR(one(45, Method::Exact).value.B, 1 / std::sqrt(2 * std::numbers::pi), 1e-15);
    // phi -> 0: A / (phi^2 ln(1/phi)) -> 1/sqrt(pi) from below, slowly (docs/carlson-reduction.md §4).
    double prev = 0;
    for (double phi : {1.0, 0.1, 0.01}) {
        const double x = phi * std::numbers::pi / 180, r = one(phi, Method::Exact).value.A / (x * x * std::log(1 / x));
        EXPECT_GT(r, prev);
        EXPECT_LT(r, 1 / rp);
        prev = r;
    }
    EXPECT_NEAR(prev * rp, 1.0, 0.01);
}
