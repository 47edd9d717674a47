// The plastic law (2.29)-(2.30): yield condition (2.25), normality (2.27), homogeneity, and the
// closed-form stress states at the ends of the ellipse and on the critical-state line (2.24).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "granflow/model/FrictionAngle.hpp"
#include "granflow/model/PlasticLaw.hpp"

using namespace granflow;

namespace {

const double kPhis[] = {0.01, 1.0, 20.0, 45.0, 70.0, 90.0};

std::vector<StrainRate> random_rates(int n, unsigned seed) {
    std::mt19937_64 g(seed);
    std::normal_distribution<double> N;
    std::vector<StrainRate> out;
    for (int i = 0; i < n; ++i) out.push_back({N(g), N(g), N(g)});
    return out;
}

}  // namespace

TEST(PlasticLaw, StressLiesOnTheYieldSurface) {
    for (double phi : kPhis) {
        const double s2 = sin2_phi(phi), e2 = 1.0 / s2;
        for (const auto& e : random_rates(2000, 7)) {
            const auto s = plastic_stress(e, s2);
            // F = (p + a)^2 + e^2 q^2 - a^2 in units of a^2. q is a difference of O(1) stresses, good to
            // ~eps, and |q| <= 1/e, so F is good to ~eps (1 + e) in rounding.
            const double tol = 8 * std::numeric_limits<double>::epsilon() * (1 + std::sqrt(e2));
            EXPECT_NEAR(yield_function(s.xx(), s.yy(), s.shear, e2), 0.0, tol) << "phi = " << phi;
        }
    }
}

TEST(PlasticLaw, StrainRateIsNormalToTheYieldSurface) {
    // (2.27): (e_xx, e_yy, 2 e_xy) = lambda (dF/dsigma_xx, dF/dsigma_yy, dF/dsigma_xy) with lambda >= 0,
    // the gradient of (2.25) taken here by central differences, independent of the derivation.
    for (double phi : {1.0, 20.0, 45.0, 90.0}) {
        const double s2 = sin2_phi(phi), e2 = 1.0 / s2;
        for (const auto& e : random_rates(200, 11)) {
            const auto s = plastic_stress(e, s2);
            const double sig[3] = {s.xx(), s.yy(), s.shear};
            double grad[3];
            for (int k = 0; k < 3; ++k) {
                double hi[3] = {sig[0], sig[1], sig[2]}, lo[3] = {sig[0], sig[1], sig[2]};
                const double h = 1e-6;
                hi[k] += h;
                lo[k] -= h;
                grad[k] = (yield_function(hi[0], hi[1], hi[2], e2) - yield_function(lo[0], lo[1], lo[2], e2)) / (2 * h);
            }
            const double rate[3] = {e.xx, e.yy, 2.0 * e.xy};
            // lambda from the largest component, then every component must match.
            int k = 0;
            for (int j = 1; j < 3; ++j)
                if (std::fabs(grad[j]) > std::fabs(grad[k])) k = j;
            const double lambda = rate[k] / grad[k];
            EXPECT_GT(lambda, 0.0);
            for (int j = 0; j < 3; ++j)
                EXPECT_NEAR(rate[j], lambda * grad[j], 1e-7 * (std::fabs(rate[j]) + std::fabs(rate[k])))
                    << "phi = " << phi << ", component " << j;
        }
    }
}

TEST(PlasticLaw, HomogeneousOfDegreeZero) {
    for (double phi : kPhis) {
        const double s2 = sin2_phi(phi);
        for (const auto& e : random_rates(200, 13)) {
            const auto s = plastic_stress(e, s2);
            // Scaling by a power of two is exact in binary: the stress must not change at all.
            for (double c : {0x1p-40, 0.5, 4.0, 0x1p40}) {
                const auto t = plastic_stress({c * e.xx, c * e.yy, c * e.xy}, s2);
                EXPECT_EQ(t.mean, s.mean);
                EXPECT_EQ(t.diff, s.diff);
                EXPECT_EQ(t.shear, s.shear);
            }
            // Other factors: equal to rounding.
            const double eps = std::numeric_limits<double>::epsilon();
            for (double c : {1e-12, 3.0, 1e12}) {
                const auto t = plastic_stress({c * e.xx, c * e.yy, c * e.xy}, s2);
                EXPECT_NEAR(t.mean, s.mean, 8 * eps);
                EXPECT_NEAR(t.diff, s.diff, 8 * eps);
                EXPECT_NEAR(t.shear, s.shear, 8 * eps);
            }
        }
    }
}

TEST(PlasticLaw, ClosedFormStatesAndTheSignOfTheRateTerm) {
    for (double phi : kPhis) {
        const double s2 = sin2_phi(phi);
        // Isotropic compaction reaches the far end of the ellipse, p = -2a, whatever e.
        auto c = plastic_stress({-1.0, -1.0, 0.0}, s2);
        EXPECT_NEAR(c.xx(), -2.0, 1e-15);
        EXPECT_NEAR(c.yy(), -2.0, 1e-15);
        // Isotropic dilation reaches the tip at the origin, p = 0 (cohesionless).
        auto d = plastic_stress({1.0, 1.0, 0.0}, s2);
        EXPECT_NEAR(d.xx(), 0.0, 1e-15);
        // Isochoric shear sits on the critical-state line: p = -a, |q|/a = 1/e = sin(phi) (2.24).
        auto s = plastic_stress({0.0, 0.0, 0.3}, s2);
        EXPECT_NEAR(s.xx(), -1.0, 1e-15);
        EXPECT_NEAR(s.shear, std::sqrt(s2), 1e-15);
        // The shear stress has the sign of the shear rate: the printed minus of (2.29) would not.
        EXPECT_GT(plastic_stress({0.1, -0.2, 0.5}, s2).shear, 0.0);
    }
}

TEST(PlasticLaw, PlasticPowerIsNonNegative) {
    // sigma_ij e_ij + a e_kk = a Delta >= 0: the rate term dissipates, for every strain rate.
    for (double phi : kPhis) {
        const double s2 = sin2_phi(phi);
        for (const auto& e : random_rates(1000, 17)) {
            const auto s = plastic_stress(e, s2);
            const double power = s.xx() * e.xx + s.yy() * e.yy + 2 * s.shear * e.xy + (e.xx + e.yy);
            EXPECT_GE(power, -1e-15);
            EXPECT_NEAR(power, plastic_delta(e, s2), 1e-13 * plastic_delta(e, s2));
        }
    }
}
