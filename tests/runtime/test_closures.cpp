// The closures of §2.2 against independent truths: the kinetic viscosity (2.50) at large T,
// the paper's k/mu ~ 4 and beta ~ 1/4, the limits as nu -> nu_inf, finite differences of the
// derivatives, and the domain policy.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "granflow/closures/Closures.hpp"
#include "granflow/base/Error.hpp"
#include "../common/TestSupport.hpp"

using namespace granflow;

namespace {

const CoefficientSource& exact() {
    static const CoefficientSource s = CoefficientSource::exact();
    return s;
}

Material paper() { return Material{}; }  // phi 20, rho_s 1000, d 5 mm, nu0 0.75, nu_inf 0.9

double one(const Closures& c, double nu, double T, int which) {
    double a, mu, k, g;
    c.evaluate(std::span<const double>(&nu, 1), std::span<const double>(&T, 1), std::span<double>(&a, 1),
               std::span<double>(&mu, 1), std::span<double>(&k, 1), std::span<double>(&g, 1));
    return which == 0 ? a : which == 1 ? mu : which == 2 ? k : g;
}

using test::expect_error;

}  // namespace

TEST(Closures, ViscosityTendsToKineticTheoryAtLargeT) {
    // (2.52) chooses beta so that (2.49) meets Jenkins' (2.50) when a -> a_T (2.51).
    ModelOptions o;
    o.beta_mode = ModelOptions::Beta::Kinetic;
    for (double phi : {15.0, 20.0, 30.0}) {
        Material m = paper();
        m.phi_deg = phi;
        m.a0 = 10.0;
        const Closures c(m, o, exact());
        for (double nu : {0.76, 0.8, 0.85, 0.89}) {
            const double T = 1e6;
            // (2.50) written out here, so that a slip in the code's shared bracket cannot cancel.
            const double G = nu * (16 - 7 * nu) / (16 * std::pow(1 - nu / m.nu_inf, 2));
            const double kinetic = (1 + M_PI / 8 * (1 / (G * G) + 2 / G + 1)) * m.rho_s * m.d * nu * G * std::sqrt(T) /
                                   std::sqrt(M_PI);
            // a_v / a_T ~ 1e-7 here: the two viscosities agree to that order.
            EXPECT_NEAR(one(c, nu, T, 1) / kinetic, 1.0, 1e-6) << "phi " << phi << " nu " << nu;
        }
    }
}

TEST(Closures, ConductivityRatioIsNearFourForDenseFlow) {
    // The paper: k/mu from (2.53) is ~4 for 0.65 < nu < 0.9. Measured: 3.97 to 4.15 with (2.46),
    // 3.97 to 4.23 with (2.45); the dense limit is 2 (1 + 9 pi/16)/(1 + pi/8) = 3.9738.
    for (double nu = 0.651; nu < 0.9; nu += 0.01) {
        EXPECT_NEAR(closures::kappa_kinetic(closures::G_savage(nu, 0.9)), 4.0, 0.16) << nu;
        EXPECT_NEAR(closures::kappa_kinetic(closures::G_jenkins(nu)), 4.0, 0.25) << nu;
    }
    EXPECT_NEAR(closures::kappa_kinetic(1e12), 2 * (1 + 9 * std::numbers::pi / 16) / (1 + std::numbers::pi / 8), 1e-10);
}

TEST(Closures, BetaIsNearAQuarterWhereThePaperSaysAndDependsOnPhi) {
    // beta (2.52) -> 2 sqrt(pi) A/(1 + pi/8) as G -> inf. With our A(phi), beta = 1/4 needs
    // A = 0.0982, i.e. phi ~ 23.6 deg; at 20 deg beta ~ 0.20, at 25 deg ~ 0.26.
    const double limit = 2 * std::sqrt(std::numbers::pi) / (1 + std::numbers::pi / 8);
    for (double phi : {20.0, 25.0}) {
        const double A = exact().at(phi).A;
        for (double nu = 0.651; nu < 0.9; nu += 0.01) {
            const double b = closures::beta_kinetic(closures::G_savage(nu, 0.9), A);
            EXPECT_NEAR(b / (limit * A), 1.0, 0.1) << "phi " << phi << " nu " << nu;
        }
    }
    EXPECT_LT(limit * exact().at(23.0).A, 0.25);
    EXPECT_GT(limit * exact().at(24.0).A, 0.25);
}

TEST(Closures, LimitsAsNuApproachesClosestPacking) {
    const double ninf = 0.9, a0 = 3.0;
    for (double gap : {1e-4, 1e-6, 1e-8}) {
        const double nu = ninf - gap;
        // G (1 - nu/nu_inf)^2 -> nu_inf (16 - 7 nu_inf)/16, and (2.45) behaves the same at 1.
        const double r = (ninf - nu) / ninf;  // ninf - nu is exact here (Sterbenz)
        // The difference is x(16 - 7x)/16 between nu and nu_inf, whose slope is below 0.25.
        EXPECT_NEAR(closures::G_savage(nu, ninf) * r * r, ninf * (16 - 7 * ninf) / 16, 0.25 * gap + 1e-15);
        // a_v = a0 [log(nu_inf - nu0) - log(nu_inf - nu)]: its slope in log(1/gap) is a0. The gap
        // itself is only known to the rounding of nu_inf - gap, eps nu_inf / gap relative.
        const double eps = std::numeric_limits<double>::epsilon();
        EXPECT_NEAR(closures::a_v(nu, 0.75, ninf, a0) - closures::a_v(ninf - 10 * gap, 0.75, ninf, a0),
                    a0 * std::log(10.0), a0 * 4 * eps * ninf / gap);
    }
    EXPECT_NEAR(closures::G_jenkins(1 - 1e-6) * 1e-12, 9.0 / 16, 1e-5);
}

TEST(Closures, DerivativesMatchFiniteDifferences) {
    for (auto radial : {ModelOptions::Radial::Savage, ModelOptions::Radial::Jenkins}) {
        ModelOptions o;
        o.radial = radial;
        Material m = paper();
        m.a0 = 50.0;
        const Closures c(m, o, exact());
        for (double nu : {0.76, 0.82, 0.88}) {
            for (double T : {1e-6, 1e-3, 1.0}) {
                double a, dn, dT;
                c.a_derivatives(std::span<const double>(&nu, 1), std::span<const double>(&T, 1), std::span<double>(&a, 1),
                                std::span<double>(&dn, 1), std::span<double>(&dT, 1));
                const double h = 1e-6, hT = 1e-6 * T;
                const double fn = (one(c, nu + h, T, 0) - one(c, nu - h, T, 0)) / (2 * h);
                const double fT = (one(c, nu, T + hT, 0) - one(c, nu, T - hT, 0)) / (2 * hT);
                EXPECT_NEAR(dn, fn, 1e-6 * std::fabs(fn)) << nu << " " << T;
                EXPECT_NEAR(dT, fT, 1e-6 * std::fabs(fT)) << nu << " " << T;
                EXPECT_EQ(a, one(c, nu, T, 0));
            }
        }
    }
}

TEST(Closures, TheFormulasAsPrinted) {
    Material m = paper();
    m.a0 = 7.0;
    const Closures c(m, ModelOptions{}, exact());
    const double nu = 0.8, T = 0.01, A = c.coefficients().A, D = c.coefficients().D;
    const double G = 0.8 * (16 - 5.6) / (16 * std::pow(1 - 0.8 / 0.9, 2));  // (2.46) by hand
    const double a = 7.0 * std::log(0.15 / 0.1) + 1000 * 0.8 * (1 + 2 * G) * 0.01;  // (2.47)
    EXPECT_NEAR(one(c, nu, T, 0), a, 1e-12 * a);
    EXPECT_NEAR(one(c, nu, T, 1), a * A * 0.005 / (0.25 * 0.1), 1e-12 * a);        // (2.49)
    EXPECT_NEAR(one(c, nu, T, 2), 4 * a * A * 0.005 / (0.25 * 0.1), 1e-12 * a);    // k = 4 mu
    EXPECT_NEAR(one(c, nu, T, 3), a * 0.25 * 0.1 * D / 0.005, 1e-12 * a);          // (2.54)
}

TEST(Closures, DomainPolicy) {
    Material m = paper();
    m.a0 = 5.0;
    const Closures c(m, ModelOptions{}, exact());
    expect_error([&] { one(c, 0.7, 1.0, 0); }, "nu[0] = 0.7 is outside the allowed range [nu0, nu_inf) = [0.75, 0.9)");
    expect_error([&] { one(c, 0.9, 1.0, 0); }, "nu[0] = 0.9 is outside");
    expect_error([&] { one(c, NAN, 1.0, 0); }, "nu[0] = nan");
    expect_error([&] { one(c, 0.8, -1e-9, 0); }, "T[0] = -1e-09 is outside the allowed range [0, inf) m^2/s^2");
    expect_error([&] { one(c, 0.8, NAN, 0); }, "T[0] = nan");
    // nu = nu0: a_v = 0, purely collisional. T = 0: the rate-independent limit.
    EXPECT_EQ(one(c, 0.75, 0.0, 0), 0.0);
    EXPECT_NEAR(one(c, 0.8, 0.0, 0), 5.0 * std::log(1.5), 1e-14);
    EXPECT_EQ(one(c, 0.8, 0.0, 1), INFINITY);
    EXPECT_EQ(one(c, 0.8, 0.0, 3), 0.0);
    // The index of the offending point is named in a batch.
    const std::vector<double> nu = {0.8, 0.8, 0.95}, T = {1, 1, 1};
    std::vector<double> a(3);
    expect_error([&] { c.a(nu, T, a); }, "nu[2] = 0.95");
}

TEST(Closures, TheReportedPolicyRefusesWhatNoCallerCanUse) {
    // evaluate_checked (the CLI's `granflow closures`, Python's granflow.closures): T in (0, inf)
    // stated one way, -0 refused with 0, every closure finite. The unchecked batch keeps its own.
    const Closures c(paper(), ModelOptions{}, exact());
    auto checked = [&](double nu, double T) {
        double a, mu, k, g;
        c.evaluate_checked(std::span<const double>(&nu, 1), std::span<const double>(&T, 1), std::span<double>(&a, 1),
                           std::span<double>(&mu, 1), std::span<double>(&k, 1), std::span<double>(&g, 1));
        return mu;
    };
    const std::string range = " is outside the allowed range (0, inf) m^2/s^2";
    for (auto [T, says] : {std::pair{0.0, "T[0] = 0" + range + "; at T = 0 (and -0) mu, zeta and k are infinite"},
                           {-0.0, "T[0] = -0" + range + "; at T = 0 (and -0)"},
                           {-1.0, "T[0] = -1" + range},
                           {double(NAN), "T[0] = nan" + range},
                           {double(INFINITY), "T[0] = inf" + range},
                           {1e308, "T[0] = 1e+308" + range + "; at nu = 0.8 the closure a = inf overflows a double"}}) {
        try {
            checked(0.8, T);
            ADD_FAILURE() << T << " was not refused";
        } catch (const BadInput& e) {
            EXPECT_EQ(e.key(), "T[0]");
            EXPECT_EQ(e.allowed(), Closures::kReportedTRange);
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    }
    expect_error([&] { checked(0.7, 1.0); }, "nu[0] = 0.7 is outside the allowed range [nu0, nu_inf) = [0.75, 0.9)");
    EXPECT_EQ(checked(0.8, 1e-3), one(c, 0.8, 1e-3, 1));  // what it lets through is the batch's value
    // The unchecked batch still returns the rate-independent limit, and the sign of -0 with it.
    EXPECT_EQ(one(c, 0.8, 0.0, 1), INFINITY);
    EXPECT_EQ(one(c, 0.8, -0.0, 1), -INFINITY);
    EXPECT_EQ(one(c, 0.8, 1e308, 0), INFINITY);
    // In a batch, the first state that overflows, and the closure that did.
    const std::vector<double> nu = {0.8, 0.85, 0.85}, T = {1e-3, 1e-3, 1e308};
    std::vector<double> a(3);
    expect_error([&] { c.evaluate_checked(nu, T, a, {}, {}, {}); }, "T[2] = 1e+308");
    const std::vector<double> zeta = {1.0, 2.0, INFINITY};
    expect_error([&] { Closures::check_finite(nu, T, {{"zeta", std::span<const double>(zeta)}}); },
                 "at nu = 0.85 the closure zeta = inf overflows a double");
}

TEST(Closures, MaterialAndOptionsAreValidated) {
    auto bad = [](Material m, const std::string& says) {
        expect_error([&] { Closures(m, ModelOptions{}, exact()); }, says);
    };
    Material m = paper();
    m.rho_s = 0;
    bad(m, "material.rho_s = 0 is outside the allowed range (0, 1e6] kg/m^3");
    m = paper();
    m.d = -1;
    bad(m, "material.d = -1");
    m = paper();
    m.nu0 = 0.95;
    bad(m, "material.nu0 = 0.95 is outside the allowed range [0, nu_inf = 0.9)");
    m = paper();
    m.phi_deg = 0;
    bad(m, "material.phi_deg = 0");
    ModelOptions o;
    o.beta = -0.1;
    expect_error([&] { Closures(paper(), o, exact()); }, "model.beta = -0.1");
}

TEST(Closures, MeanStressIsTheNewtonianFormOfTwoThirtySix) {
    Material m = paper();
    m.a0 = 20.0;
    const Closures c(m, ModelOptions{}, exact());
    const std::vector<double> nu = {0.8, 0.8}, T = {0.01, 0.01}, exx = {0.0, 0.3}, eyy = {0.0, -0.1}, exy = {0.5, 0.2};
    std::vector<double> sxx(2), syy(2), sxy(2), a(2), mu(2), zeta(2), ax(2), ay(2), axy(2);
    c.mean_stress(nu, T, exx, eyy, exy, sxx, syy, sxy);
    c.evaluate(nu, T, a, mu, {}, {});
    c.zeta(nu, T, zeta);
    // Simple shear: sigma_xy = 2 mu e_xy, sigma_xx = sigma_yy = -a (3.4).
    EXPECT_NEAR(sxy[0], 2 * mu[0] * 0.5, 1e-12 * mu[0]);
    EXPECT_EQ(sxx[0], -a[0]);
    EXPECT_EQ(syy[0], -a[0]);
    // General: (2.36) term by term.
    EXPECT_NEAR(sxx[1], 2 * mu[1] * 0.3 + (zeta[1] - mu[1]) * 0.2 - a[1], 1e-10 * a[1]);
    EXPECT_NEAR(syy[1], 2 * mu[1] * -0.1 + (zeta[1] - mu[1]) * 0.2 - a[1], 1e-10 * a[1]);
    // Anisotropic: the normal-stress difference carries A_normal/A more.
    c.mean_stress(nu, T, exx, eyy, exy, ax, ay, axy, true);
    const double ratio = c.coefficients().A_normal / c.coefficients().A;
    EXPECT_NEAR((ax[1] - ay[1]) / (sxx[1] - syy[1]), ratio, 1e-12);
    EXPECT_EQ(axy[1], sxy[1]);
}

TEST(Closures, ScalarIsTheBatchOfOne) {
    Material m = paper();
    m.a0 = 3.0;
    const Closures c(m, ModelOptions{}, exact());
    std::vector<double> nu, T;
    for (int i = 0; i < 50; ++i) nu.push_back(0.75 + 0.003 * i), T.push_back(1e-4 * (i + 1));
    std::vector<double> a(50), mu(50), k(50), g(50);
    c.evaluate(nu, T, a, mu, k, g);
    for (int i = 0; i < 50; ++i) {
        EXPECT_EQ(a[i], one(c, nu[i], T[i], 0));
        EXPECT_EQ(k[i], one(c, nu[i], T[i], 2));
        EXPECT_EQ(g[i], one(c, nu[i], T[i], 3));
    }
}
