// The first-order response by finite differences of the full average (2.32) at small <e>:
// independent of the derivative-of-the-Gaussian step that cubature, Monte Carlo and the exact
// reduction share.
#include <gtest/gtest.h>

#include <cmath>

#include "granflow/averaging/GaussianAverage.hpp"

using namespace granflow;
using namespace granflow::tablegen;

namespace {
Coefficients exact(double phi) { return estimate(std::span<const double>(&phi, 1), Method::Exact).front().value; }
}  // namespace

TEST(FirstOrder, CentralDifferencesOfTheMeanStressGiveTheCoefficients) {
    MonteCarloOptions o;
    o.samples = 300000;
    const double delta = 0.01;  // <e>/eps; the O(delta^2) bias is below 1e-3 relative
    for (double phi : {20.0, 90.0}) {
        const Coefficients c = exact(phi);
        const double shear[3] = {0, 0, 1}, pure[3] = {1, -1, 0}, bulk[3] = {1, 1, 0};
        const auto s = mean_stress_slope(phi, shear, delta, o);
        EXPECT_NEAR(s.sxy, 2 * c.A, 4 * s.sxy_err + 1e-3 * c.A) << "shear mode, phi " << phi;
        EXPECT_NEAR(s.sxx, 0.0, 4 * s.sxx_err);
        const auto p = mean_stress_slope(phi, pure, delta, o);
        EXPECT_NEAR(p.sxx, 2 * c.A_normal, 4 * p.sxx_err + 1e-3 * c.A_normal) << "pure-shear mode, phi " << phi;
        EXPECT_NEAR(p.syy, -2 * c.A_normal, 4 * p.syy_err + 1e-3 * c.A_normal);
        EXPECT_NEAR(p.sxy, 0.0, 4 * p.sxy_err);
        const auto b = mean_stress_slope(phi, bulk, delta, o);
        EXPECT_NEAR(b.sxx, 2 * c.B, 4 * b.sxx_err + 1e-3 * c.B) << "bulk mode, phi " << phi;
        // The errors are small enough for the test to mean something: a few percent at most.
        EXPECT_LT(s.sxy_err, 0.02 * c.A);
    }
}

TEST(FirstOrder, AtZeroMeanTheStressIsTheCentreOfTheEllipse) {
    MonteCarloOptions o;
    o.samples = 100000;
    const double z[1] = {0.0};
    const auto r = mean_stress_average(20.0, z, z, z, o).front();
    EXPECT_NEAR(r.sxx, -1.0, 4 * r.sxx_err);  // <sigma> = -a delta at <e> = 0
    EXPECT_NEAR(r.syy, -1.0, 4 * r.syy_err);
    EXPECT_NEAR(r.sxy, 0.0, 4 * r.sxy_err);
}

TEST(FirstOrder, FarFromZeroTheAverageIsRateIndependent) {
    // Hibler's other limit: eps << |<e>| gives back the plastic law at <e>, here pure shear:
    // sigma_xy/a -> sin(phi) on the critical-state line.
    MonteCarloOptions o;
    o.samples = 20000;
    const double zero[1] = {0.0}, big[1] = {1e4};
    const auto r = mean_stress_average(20.0, zero, zero, big, o).front();
    EXPECT_NEAR(r.sxy, std::sin(20.0 * M_PI / 180), 1e-6);
}
