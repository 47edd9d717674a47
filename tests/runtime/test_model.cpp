// The one closure model (Model.hpp) against independent truths: its scalar path against the batch
// kernel (a second implementation, vectorised with libmvec), every derivative against central
// finite differences of the values, the inverse nu(a, T) against a(nu, T), and the derivatives
// of (2.52) and (2.53) against finite differences in G.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "granflow/closures/Closures.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/model/Model.hpp"

using namespace granflow;

namespace {

// Every combination of the three model switches.
std::vector<ModelOptions> all_options() {
    std::vector<ModelOptions> v;
    for (int k = 0; k < 8; ++k) {
        ModelOptions o;
        o.beta_mode = k & 1 ? ModelOptions::Beta::Kinetic : ModelOptions::Beta::Constant;
        o.conductivity_mode = k & 2 ? ModelOptions::Conductivity::Kinetic : ModelOptions::Conductivity::Constant;
        o.radial = k & 4 ? ModelOptions::Radial::Jenkins : ModelOptions::Radial::Savage;
        v.push_back(o);
    }
    return v;
}

Model paper_model(const ModelOptions& o) { return Model(Material{}, o, exact_coefficients(20.0).value); }

double rel(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

}  // namespace

TEST(Model, ScalarPathAgreesWithTheBatchKernel) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> nu_d(0.75, 0.899), lt(-8, 1);
    for (const auto& o : all_options()) {
        const Model m = paper_model(o);
        const Closures c(m);
        std::vector<double> nu(37), T(37), a(37), mu(37), k(37), g(37), zeta(37);
        for (std::size_t i = 0; i < nu.size(); ++i) nu[i] = nu_d(rng), T[i] = std::pow(10.0, lt(rng));
        c.evaluate(nu, T, a, mu, k, g);
        c.zeta(nu, T, zeta);
        for (std::size_t i = 0; i < nu.size(); ++i) {
            const ClosurePoint p = m.point(nu[i], T[i]);
            // libmvec's log is within 4 ulp of the scalar one; a_v = a0 (log(nu_inf - nu0) - log(nu_inf - nu))
            // cancels near nu0, which scales that by (|L0| + |L|) a0 / a. Plus a few ulp of arithmetic.
            const Material& mat = m.material();
            const double cond = mat.a0 * (std::fabs(std::log(mat.nu_inf - mat.nu0)) + std::fabs(std::log(mat.nu_inf - nu[i])));
            const double tol = 8 * 2.3e-16 * cond / a[i] + 2e-15;
            EXPECT_LT(rel(p.a, a[i]), tol);
            EXPECT_LT(rel(p.mu, mu[i]), tol);
            EXPECT_LT(rel(p.k, k[i]), tol);
            EXPECT_LT(rel(p.gamma, g[i]), tol);
            EXPECT_LT(rel(p.zeta, zeta[i]), tol);
        }
    }
}

TEST(Model, DerivativesMatchCentralDifferences) {
    // Central differences with step h: error ~ h^2 f''' / 6 + eps f / h; h = 1e-6 relative leaves
    // about 1e-9 relative, so 1e-6 is a test that a wrong term (any factor) fails.
    for (const auto& o : all_options()) {
        const Model m = paper_model(o);
        for (double nu : {0.76, 0.82, 0.88, 0.895})
            for (double T : {1e-6, 1e-3, 0.3}) {
                const ClosurePoint p = m.point(nu, T);
                const double hn = 1e-6 * (0.9 - nu), hT = 1e-6 * T;
                const ClosurePoint np = m.point(nu + hn, T), nm = m.point(nu - hn, T);
                const ClosurePoint tp = m.point(nu, T + hT), tm = m.point(nu, T - hT);
                auto dn = [&](double ClosurePoint::*f) { return (np.*f - nm.*f) / (2 * hn); };
                auto dT = [&](double ClosurePoint::*f) { return (tp.*f - tm.*f) / (2 * hT); };
                const std::pair<double ClosurePoint::*, double ClosurePoint::*> by_nu[] = {
                    {&ClosurePoint::a, &ClosurePoint::da_dnu},     {&ClosurePoint::mu, &ClosurePoint::dmu_dnu},
                    {&ClosurePoint::zeta, &ClosurePoint::dzeta_dnu}, {&ClosurePoint::k, &ClosurePoint::dk_dnu},
                    {&ClosurePoint::gamma, &ClosurePoint::dgamma_dnu}};
                const std::pair<double ClosurePoint::*, double ClosurePoint::*> by_T[] = {
                    {&ClosurePoint::a, &ClosurePoint::da_dT},     {&ClosurePoint::mu, &ClosurePoint::dmu_dT},
                    {&ClosurePoint::zeta, &ClosurePoint::dzeta_dT}, {&ClosurePoint::k, &ClosurePoint::dk_dT},
                    {&ClosurePoint::gamma, &ClosurePoint::dgamma_dT}};
                for (const auto& [f, df] : by_nu) {
                    const double fd = dn(f), scale = std::fabs(p.*f) / (0.9 - nu);  // the derivative's natural size
                    EXPECT_LT(std::fabs(p.*df - fd), 1e-6 * std::max(std::fabs(fd), scale)) << nu << " " << T;
                }
                for (const auto& [f, df] : by_T) {
                    const double fd = dT(f), scale = std::fabs(p.*f) / T;
                    EXPECT_LT(std::fabs(p.*df - fd), 1e-6 * std::max(std::fabs(fd), scale)) << nu << " " << T;
                }
            }
    }
}

TEST(Model, KineticBetaAndConductivityDerivativesMatchDifferencesInG) {
    const double A = exact_coefficients(20.0).value.A;
    for (double G : {0.05, 0.5, 3.0, 40.0, 900.0}) {
        const double h = 1e-6 * G;
        const double fb = (closures::beta_kinetic(G + h, A) - closures::beta_kinetic(G - h, A)) / (2 * h);
        const double fk = (closures::kappa_kinetic(G + h) - closures::kappa_kinetic(G - h)) / (2 * h);
        EXPECT_LT(std::fabs(closures::dbeta_kinetic_dG(G, A) - fb), 1e-7 * closures::beta_kinetic(G, A) / G) << G;
        EXPECT_LT(std::fabs(closures::dkappa_kinetic_dG(G) - fk), 1e-7 * closures::kappa_kinetic(G) / G) << G;
    }
}

TEST(Model, InverseOfTheYieldSizeRoundTrips) {
    for (const auto& o : all_options()) {
        const Model m = paper_model(o);
        for (double a0 : {1.0, 466.5})
            for (double nu : {0.7501, 0.8, 0.86, 0.8999})
                for (double T : {0.0, 1e-4, 2e-2}) {
                    const double a = m.a_v(nu, a0) + m.a_T(nu, T);
                    const NuOfA r = m.nu_of_a(a, T, a0, 0.9 - 1e-12, 0.8);
                    EXPECT_NEAR(r.nu, nu, 1e-13) << a0 << " " << nu << " " << T;
                    // dnu/da = 1 / (da/dnu) and dnu/dT = -(da/dT)/(da/dnu) at fixed a0: implicit differentiation.
                    const double dadnu = m.da_dnu(nu, T, a0);
                    EXPECT_LT(rel(r.dnu_da, 1.0 / dadnu), 1e-9);
                    EXPECT_LT(rel(r.dnu_dT, -m.da_dT(nu) / dadnu), 1e-9);
                }
    }
}

TEST(Model, InverseRefusesWhatNoSolidsFractionGives) {
    const Model m = paper_model({});
    try {
        m.nu_of_a(1.0, 10.0, 10.0, 0.89, 0.8);  // T alone gives far more than a = 1 Pa at nu0
        FAIL() << "no error";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "T");
        EXPECT_NE(std::string(e.what()).find("below nu0"), std::string::npos) << e.what();
    }
}

TEST(Model, ValidationNamesTheField) {
    Material m;
    m.rho_s = -1;
    try {
        Model(m, {}, exact_coefficients(20.0).value);
        FAIL() << "no error";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "material.rho_s");
        EXPECT_EQ(e.value(), "-1");
        EXPECT_EQ(std::string(e.what()), "material.rho_s = -1 is outside the allowed range (0, 1e6] kg/m^3");
    }
    ModelOptions o;
    o.beta_mode = ModelOptions::Beta::Kinetic;
    Coefficients none;
    none.A = std::nan("");
    EXPECT_THROW(Model(Material{}, o, none), Error);  // (2.52) needs A
}

TEST(Model, PointAtTheRateIndependentLimit) {
    // T = 0: a = a_v, gamma = 0, and mu, zeta, k infinite (Closures.hpp's domain policy).
    const Model m = paper_model({});
    const ClosurePoint p = m.point(0.85, 0.0);
    EXPECT_DOUBLE_EQ(p.a, m.a_v(0.85));
    EXPECT_EQ(p.gamma, 0.0);
    EXPECT_TRUE(std::isinf(p.mu) && std::isinf(p.k));
}

TEST(Model, ValuesPathAgreesWithThePointPath) {
    for (const auto& o : all_options()) {
        const Model m = paper_model(o);
        for (double nu : {0.751, 0.8, 0.899})
            for (double T : {1e-7, 1e-2}) {
                const ClosurePoint p = m.point(nu, T);
                const ClosureValues v = m.values(nu, T);
                EXPECT_LT(rel(v.a, p.a), 1e-13);
                EXPECT_LT(rel(v.mu, p.mu), 1e-13);
                EXPECT_LT(rel(v.k, p.k), 1e-13);
                EXPECT_LT(rel(v.gamma, p.gamma), 1e-13);
            }
    }
}
