// The full Gaussian average (2.32) at a finite mean strain rate (FullAverage.hpp), against
// independent truths: the exact first-order coefficients (Carlson) as m -> 0, the rigid-plastic
// asymptote as m -> infinity (both derived in docs/full-average.md §3), direct quadrature of the
// radial integrals, Monte Carlo and Sobol at held-out points, and physical identities (symmetry,
// non-negative dissipation).
#include <gtest/gtest.h>
#include <gsl/gsl_integration.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "granflow/base/Error.hpp"
#include "granflow/model/FrictionAngle.hpp"
#include "granflow/averaging/FullAverage.hpp"

using namespace granflow;
using namespace granflow::tablegen;

namespace {

FullAverage average(double phi, MeanStrainRate m, Method method = Method::Cubature, double tol = 1e-12,
                    std::size_t samples = 1000000) {
    EstimateOptions o;
    o.cubature.rel_tol = tol;
    o.montecarlo.samples = samples;
    const FullAveragePoint p{phi, m};
    return full_average(std::span<const FullAveragePoint>(&p, 1), method, o).front();
}

FullAverage shear(double phi, double m, double tol = 1e-12) { return average(phi, {0, 0, m}, Method::Cubature, tol); }

Coefficients exact(double phi) { return estimate(std::span<const double>(&phi, 1), Method::Exact).front().value; }

double sin_phi(double phi) { return std::sin(phi * std::numbers::pi / 180); }

// int_0^inf r^n exp(-(r - t)^2/2) dr by GSL's adaptive quadrature, times exp(-(M^2 - t^2)/2).
double radial_by_quadrature(int n, double t, double M) {
    gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
    std::function<double(double)> f = [&](double r) { return std::pow(r, n) * std::exp(-0.5 * (r - t) * (r - t)); };
    gsl_function g{[](double r, void* p) { return (*static_cast<std::function<double(double)>*>(p))(r); }, &f};
    double v = 0, e = 0;
    gsl_integration_qagiu(&g, 0, 0, 1e-13, 1000, w, &v, &e);
    gsl_integration_workspace_free(w);
    return v * std::exp(-0.5 * (M * M - t * t));
}

}  // namespace

TEST(FullAverage, RadialClosedFormsMatchQuadrature) {
    for (double M : {0.0, 0.3, 2.0, 7.0})
        for (double frac : {-1.0, -0.6, -0.1, 0.0, 0.05, 0.5, 1.0}) {
            const double t = frac * M;
            const RadialParts r = radial_parts(t, M * M - t * t, M);
            const double odd2 = radial_by_quadrature(2, t, M) - radial_by_quadrature(2, -t, M);
            const double even3 = radial_by_quadrature(3, t, M) + radial_by_quadrature(3, -t, M);
            EXPECT_NEAR(r.odd2, odd2, 1e-12 * (1 + std::fabs(odd2))) << "t = " << t << ", M = " << M;
            EXPECT_NEAR(r.even3, even3, 1e-12 * (1 + even3)) << "t = " << t << ", M = " << M;
        }
}

TEST(FullAverage, AtZeroMeanItIsTheExactDissipationCoefficient) {
    // E_Delta(0) = <Delta(z)> = D (2.39), H = 0.
    for (double phi : {0.5, 5.0, 20.0, 45.0, 90.0}) {
        const FullAverage r = shear(phi, 0.0);
        const double D = exact(phi).D;
        EXPECT_TRUE(r.converged);
        EXPECT_LE(std::fabs(r.E_Delta - D), r.E_Delta_error + 4e-16 * D) << "phi = " << phi;
        EXPECT_LT(r.E_Delta_error, 1e-12 * D);  // the requested tolerance
        EXPECT_LE(std::fabs(r.dissipation - D), r.dissipation_error + 4e-16 * D) << "phi = " << phi;
        for (double h : r.H) EXPECT_EQ(h, 0.0);
    }
}

TEST(FullAverage, SmallMeanGivesTheFirstOrderCoefficients) {
    // H_xy = 2 A m + O(m^3), E_Delta = D + 2 A m^2 + O(m^4): Richardson over m and 2m removes the
    // next term, leaving O(m^4) relative.
    for (double phi : {0.5, 20.0, 45.0, 90.0}) {
        const Coefficients c = exact(phi);
        const double m = 2e-3;
        const FullAverage a = shear(phi, m), b = shear(phi, 2 * m);
        const double slope = (4 * a.H[2] / m - b.H[2] / (2 * m)) / 3;
        EXPECT_NEAR(slope, 2 * c.A, 1e-9 * 2 * c.A) << "phi = " << phi;
        const double mm = 2e-2;
        const FullAverage x = shear(phi, mm), y = shear(phi, 2 * mm);
        const double curv = (4 * (x.E_Delta - c.D) / (mm * mm) - (y.E_Delta - c.D) / (4 * mm * mm)) / 3;
        EXPECT_NEAR(curv, 2 * c.A, 1e-6 * 2 * c.A) << "phi = " << phi;
    }
}

TEST(FullAverage, LargeMeanApproachesTheRigidPlasticLaw) {
    // H_xy = s - (1 + s^2)/(4 s m^2) + O(s (s m)^-4), E_Delta = 2 s m + (1 + s^2)/(2 s m) +
    // O(s m (s m)^-4): the expansion is in 1/(s m)^2, so the remainders are bounded as below.
    for (double phi : {0.5, 20.0, 45.0, 90.0})
        for (double m : {1e4, 1e5, 1e6}) {
            const double s = sin_phi(phi), c = (1 + s * s) / (4 * s);
            const FullAverage r = shear(phi, m);
            EXPECT_TRUE(r.converged) << "phi = " << phi << ", m = " << m;
            const double h = s - c / (m * m), e = 2 * s * m + 2 * c / m;
            const double sm4 = std::pow(s * m, 4);
            EXPECT_LE(std::fabs(r.H[2] - h), r.H_error[2] + 2e-15 * s + 10 * s / sm4)
                << "phi = " << phi << ", m = " << m;
            EXPECT_NEAR(r.E_Delta, e, 2e-12 * e + 10 * e / sm4) << "phi = " << phi << ", m = " << m;
            // The distance from yield, integrated as such, keeps its relative accuracy there.
            const double d = c / (m * m);
            EXPECT_NEAR(r.H_xy_deficit, d, 2e-12 * d + 10 * d / (s * m * s * m)) << "phi = " << phi << ", m = " << m;
            // gamma/(a eps) = (1 + s^2)/(s m) (1 + O((s m)^-2)), from the two expansions above.
            const double g = 4 * c / m;
            EXPECT_NEAR(r.dissipation, g, 2e-12 * g + 10 * g / (s * m * s * m)) << "phi = " << phi << ", m = " << m;
            EXPECT_LT(r.H_error[2], 1e-12 * s);
        }
}

TEST(FullAverage, CubatureAgreesWithMonteCarloAndSobolAtHeldOutMeans) {
    // Means that no other test uses, general directions included.
    const std::pair<double, MeanStrainRate> cases[] = {
        {20.0, {0, 0, 2.1561}}, {3.0, {0, 0, 0.7}}, {33.0, {0.4, -1.1, 1.7}}, {70.0, {-2.5, 0.3, 0.2}},
        {12.0, {0.9, 0.9, 0}},  {20.0, {0, 0, 40}}};
    for (const auto& [phi, m] : cases) {
        const FullAverage c = average(phi, m);
        ASSERT_TRUE(c.converged);
        for (Method method : {Method::MonteCarlo, Method::Sobol}) {
            const FullAverage r = average(phi, m, method, 1e-12, 400000);
            for (int k = 0; k < 3; ++k)
                EXPECT_LE(std::fabs(r.H[k] - c.H[k]), 4.5 * r.H_error[k] + c.H_error[k] + 1e-15)
                    << to_string(method) << " H[" << k << "] at phi = " << phi;
            EXPECT_LE(std::fabs(r.E_Delta - c.E_Delta), 4.5 * r.E_Delta_error + c.E_Delta_error);
            EXPECT_LE(std::fabs(r.H_xy_deficit - c.H_xy_deficit), 4.5 * r.H_xy_deficit_error + c.H_xy_deficit_error);
            EXPECT_LE(std::fabs(r.dissipation - c.dissipation), 4.5 * r.dissipation_error + c.dissipation_error)
                << to_string(method) << " dissipation at phi = " << phi;
        }
    }
}

TEST(FullAverage, ErrorEstimatesBoundTheTrueError) {
    // At loose tolerances, against the same average at 1e-12 (whose own estimate is ~1e-13).
    for (double phi : {0.5, 8.0, 20.0, 60.0, 90.0})
        for (double m : {0.05, 1.3, 2.2, 15.0, 300.0}) {
            const FullAverage ref = shear(phi, m);
            for (double tol : {1e-5, 1e-8, 1e-10}) {
                const FullAverage r = shear(phi, m, tol);
                EXPECT_LE(std::fabs(r.H[2] - ref.H[2]), r.H_error[2] + ref.H_error[2]) << phi << " " << m << " " << tol;
                EXPECT_LE(std::fabs(r.E_Delta - ref.E_Delta), r.E_Delta_error + ref.E_Delta_error)
                    << phi << " " << m << " " << tol;
                EXPECT_LE(r.H_error[2], tol * std::fabs(r.H[2]) * 1.01 + 1e-13 * std::fabs(r.H[2]));
            }
        }
}

TEST(FullAverage, DissipationAndYieldDeficitTwoWaysAgree) {
    // gamma/(a eps) is integrated as E[div g(m + z)] (Stein's lemma); it must equal E_Delta - H:m,
    // the definition, where that difference has not lost its digits. Likewise sin(phi) - H_xy.
    const std::pair<double, MeanStrainRate> cases[] = {
        {20.0, {0, 0, 2.1561}}, {0.5, {0, 0, 3}}, {33.0, {0.4, -1.1, 1.7}}, {70.0, {-2.5, 0.3, 0.2}}, {90.0, {0, 0, 8}}};
    for (const auto& [phi, m] : cases) {
        const FullAverage r = average(phi, m);
        const double hm = r.H[0] * m.xx + r.H[1] * m.yy + 2 * r.H[2] * m.xy;
        const double bound = r.E_Delta_error + std::fabs(m.xx) * r.H_error[0] + std::fabs(m.yy) * r.H_error[1] +
                             2 * std::fabs(m.xy) * r.H_error[2] + r.dissipation_error + 4e-16 * (r.E_Delta + std::fabs(hm));
        EXPECT_LE(std::fabs(r.E_Delta - hm - r.dissipation), bound) << "phi = " << phi;
        // And the distance from yield is sin(phi) - H_xy.
        EXPECT_LE(std::fabs(sin_phi(phi) - r.H[2] - r.H_xy_deficit), r.H_error[2] + r.H_xy_deficit_error + 4e-16)
            << "phi = " << phi;
    }
}

TEST(FullAverage, SymmetriesAndNonNegativeDissipation) {
    // Swapping xx and yy swaps H_xx and H_yy; reversing the mean reverses H and keeps E_Delta;
    // along e_xy alone, H_xx = H_yy = 0. The dissipation E[g(m + z):z] is >= 0 (g is the gradient
    // of the convex Delta; Stein's lemma).
    const MeanStrainRate m{0.8, -0.3, 1.4}, swapped{-0.3, 0.8, 1.4}, reversed{-0.8, 0.3, -1.4};
    const FullAverage a = average(27, m), b = average(27, swapped), c = average(27, reversed);
    EXPECT_NEAR(a.H[0], b.H[1], a.H_error[0] + b.H_error[1]);
    EXPECT_NEAR(a.H[1], b.H[0], a.H_error[1] + b.H_error[0]);
    EXPECT_NEAR(a.H[2], b.H[2], a.H_error[2] + b.H_error[2]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.H[k], -c.H[k], a.H_error[k] + c.H_error[k]);
    EXPECT_NEAR(a.E_Delta, c.E_Delta, a.E_Delta_error + c.E_Delta_error);
    for (double phi : {1.0, 20.0, 90.0})
        for (double mxy : {0.5, 2.0, 50.0}) {
            const FullAverage r = shear(phi, mxy);
            EXPECT_LE(std::fabs(r.H[0]), 1e-12 * r.H[2]);
            EXPECT_LE(std::fabs(r.H[1]), 1e-12 * r.H[2]);
            EXPECT_GT(r.dissipation, 0.0) << phi << " " << mxy;
            EXPECT_LT(r.H[2], sin_phi(phi));  // below yield
        }
}

TEST(FullAverage, RefusesWhatHasNoAnswer) {
    const FullAveragePoint p{20, {0, 0, 1e9}};
    EXPECT_THROW(full_average(std::span<const FullAveragePoint>(&p, 1), Method::Cubature), BadInput);
    const FullAveragePoint q{20, {NAN, 0, 1}};
    try {
        full_average(std::span<const FullAveragePoint>(&q, 1), Method::Cubature);
        FAIL();
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "mean_xx");
    }
    const FullAveragePoint r{20, {0, 0, 1}};
    try {
        full_average(std::span<const FullAveragePoint>(&r, 1), Method::Exact);
        FAIL();
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "method");
        EXPECT_NE(std::string(e.what()).find("no closed form"), std::string::npos) << e.what();
    }
    const FullAveragePoint bad_phi{0, {0, 0, 1}};
    EXPECT_THROW(full_average(std::span<const FullAveragePoint>(&bad_phi, 1), Method::MonteCarlo), BadInput);
}

TEST(FullAverage, SimpleShearBalanceHoldsUnderMonteCarlo) {
    // At the root of 4 H_xy(m) m = E_Delta(m), production minus dissipation evaluated by Monte
    // Carlo is zero within its error; in first order (H_xy = 2 A m, E_Delta -> D) the same balance
    // gives m = (D/A)^(1/2)/2 (3.2), which the full one must not reproduce (docs/model.md §5).
    const double phi[] = {5.0, 20.0, 60.0};
    const auto roots = shear_balance(phi);
    for (const auto& r : roots) {
        EXPECT_LT(r.m_error, 1e-10 * r.m);
        const FullAverage mc = average(r.phi_deg, {0, 0, r.m}, Method::MonteCarlo, 1e-12, 2000000);
        const double residual = 4 * mc.H[2] * r.m - mc.E_Delta;
        EXPECT_LE(std::fabs(residual), 4.5 * (4 * r.m * mc.H_error[2] + mc.E_Delta_error)) << "phi = " << r.phi_deg;
        const Coefficients c = exact(r.phi_deg);
        EXPECT_GT(std::fabs(r.m - 0.5 * std::sqrt(c.D / c.A)), 0.02 * r.m) << "phi = " << r.phi_deg;
        EXPECT_LT(r.stress_ratio, c.stress_ratio());
        EXPECT_NEAR(r.stress_ratio, mc.H[2], 4.5 * mc.H_error[2]);
    }
}
