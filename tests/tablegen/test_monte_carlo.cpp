// Monte Carlo (pseudo-random) and randomly shifted Sobol estimates of (2.32): within a few
// standard errors of the exact values, honest standard errors, and their convergence rates.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_forms.hpp"
#include "../common/TestSupport.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/averaging/GaussianAverage.hpp"

using namespace granflow;
using namespace granflow::tablegen;

namespace {

CoefficientEstimate run(Method m, double phi, std::size_t n, std::uint64_t seed = 1998) {
    EstimateOptions o;
    o.montecarlo.samples = n;
    o.montecarlo.seed = seed;
    return estimate(std::span<const double>(&phi, 1), m, o).front();
}

double exact_A(double phi) { return estimate(std::span<const double>(&phi, 1), Method::Exact).front().value.A; }

void expect_within_sigmas(const CoefficientEstimate& r, double sigmas) {
    const auto e = estimate(std::span<const double>(&r.phi_deg, 1), Method::Exact).front();
    EXPECT_LE(std::fabs(r.value.A - e.value.A), sigmas * r.error.A) << "A at " << r.phi_deg;
    EXPECT_LE(std::fabs(r.value.A_normal - e.value.A_normal), sigmas * r.error.A_normal) << "A_n at " << r.phi_deg;
    EXPECT_LE(std::fabs(r.value.B - e.value.B), sigmas * r.error.B) << "B at " << r.phi_deg;
    EXPECT_LE(std::fabs(r.value.D - e.value.D), sigmas * r.error.D) << "D at " << r.phi_deg;
    EXPECT_LE(std::fabs(r.value.stress_ratio() - e.value.stress_ratio()), sigmas * r.derived_error.stress_ratio);
    EXPECT_LE(std::fabs(r.value.zeta_over_mu() - e.value.zeta_over_mu()), sigmas * r.derived_error.zeta_over_mu);
    for (auto k : {jidx(0, 2), jidx(1, 2), jidx(2, 0), jidx(2, 1)})
        EXPECT_LE(std::fabs(r.jacobian[k]), sigmas * r.jacobian_error[k]) << "zero entry " << k;
}


}  // namespace

TEST(MonteCarlo, AgreesWithExactWithinFourStandardErrors) {
    for (double phi : {0.01, 1.0, 20.0, 45.0, 90.0}) expect_within_sigmas(run(Method::MonteCarlo, phi, 200000), 4.0);
}

TEST(MonteCarlo, ClosedFormAtNinetyDegrees) {
    const auto r = run(Method::MonteCarlo, 90.0, 400000, 5);
    const Coefficients k = test::closed_form_90();
    EXPECT_NEAR(r.value.A, k.A, 4 * r.error.A);
    EXPECT_NEAR(r.value.D, k.D, 4 * r.error.D);
}

TEST(MonteCarlo, StandardErrorIsHonest) {
    // Over independent seeds, (estimate - exact)/stderr must have unit spread.
    const double phi = 20.0, ex = exact_A(phi);
    double s = 0, ss = 0;
    const int n = 60;
    for (int seed = 1; seed <= n; ++seed) {
        const auto r = run(Method::MonteCarlo, phi, 20000, static_cast<std::uint64_t>(seed));
        const double z = (r.value.A - ex) / r.error.A;
        s += z, ss += z * z;
    }
    const double mean = s / n, sd = std::sqrt(ss / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
    EXPECT_GT(sd, 0.7);  // chi distribution of 60 draws: 0.7 and 1.3 are beyond 3 sigma
    EXPECT_LT(sd, 1.3);
}

TEST(MonteCarlo, TrueErrorFallsAsOneOverRootN) {
    // The root-mean-square of the true error over 24 seeds, not the estimated standard error.
    const double phi = 20.0;
    const double ex = estimate(std::span<const double>(&phi, 1), Method::Exact).front().value.D;
    std::vector<double> n, rms;
    for (std::size_t N = 1000; N <= 64000; N *= 4) {
        double ss = 0;
        for (int seed = 1; seed <= 24; ++seed) ss += std::pow(run(Method::MonteCarlo, phi, N, seed).value.D - ex, 2);
        n.push_back(static_cast<double>(N));
        rms.push_back(std::sqrt(ss / 24));
    }
    EXPECT_NEAR(test::loglog_slope(n, rms), -0.5, 0.15);
}

TEST(Sobol, AgreesWithExactWithinFourStandardErrors) {
    for (double phi : {0.01, 1.0, 20.0, 90.0}) expect_within_sigmas(run(Method::Sobol, phi, 1 << 18), 4.0);
}

TEST(Sobol, ConvergesFasterThanMonteCarlo) {
    std::vector<double> n, se;
    for (std::size_t N = 1 << 12; N <= (1u << 20); N *= 4) {
        n.push_back(static_cast<double>(N));
        se.push_back(run(Method::Sobol, 20.0, N).error.A);
    }
    EXPECT_LT(test::loglog_slope(n, se), -0.75);
    const auto mc = run(Method::MonteCarlo, 20.0, 1 << 20), qmc = run(Method::Sobol, 20.0, 1 << 20);
    EXPECT_LT(qmc.error.A * 10, mc.error.A);
}

TEST(MonteCarlo, SeedsReproduceAndPhiGetsItsOwnStream) {
    const auto a = run(Method::MonteCarlo, 20.0, 5000, 42), b = run(Method::MonteCarlo, 20.0, 5000, 42);
    EXPECT_EQ(a.value.A, b.value.A);
    EXPECT_NE(run(Method::MonteCarlo, 20.0, 5000, 43).value.A, a.value.A);
    EXPECT_NE(stream_seed(42, 20.0), stream_seed(42, 20.5));
    EXPECT_EQ(a.evaluations, 5000u);
}

TEST(MonteCarlo, RefusesTooFewSamples) {
    EstimateOptions o;
    o.montecarlo.samples = 10;
    const double phi = 20;
    EXPECT_THROW(estimate(std::span<const double>(&phi, 1), Method::MonteCarlo, o), Error);
}
