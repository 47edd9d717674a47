// Piecewise-polynomial interpolation in phi: exact on polynomials of its degree, its designed
// order of convergence, the per-octave index, and no extrapolation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../common/TestSupport.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/tables/PhiInterpolant.hpp"

using namespace granflow;

namespace {

std::vector<double> octave_grid(double lo, double hi, int m) {
    std::vector<double> g;
    for (int k = -8; k < 8; ++k)
        for (int j = 0; j < m; ++j) {
            const double v = std::ldexp(1.0 + double(j) / m, k);
            if (v >= lo && v <= hi) g.push_back(v);
        }
    return g;
}


}  // namespace

TEST(PhiInterpolant, ExactOnPolynomialsOfItsDegree) {
    const auto g = octave_grid(1.0, 64.0, 8);
    for (int p : {1, 3, 5, 7}) {
        std::vector<double> y;
        for (double x : g) y.push_back(std::pow(x / 64.0, p) - 0.3 * x / 64.0 + 2.0);
        const PhiInterpolant f(g, {y}, p);
        for (double x = 1.0; x <= 64.0; x += 0.173) {
            double v;
            f.evaluate(std::span<const double>(&x, 1), std::span<double>(&v, 1));
            EXPECT_NEAR(v, std::pow(x / 64.0, p) - 0.3 * x / 64.0 + 2.0, 1e-14) << "degree " << p << " at " << x;
        }
    }
}

TEST(PhiInterpolant, ConvergesAtTheDesignedOrder) {
    // A smooth function on uniform grids: away from the ends, where stencils are centred, the
    // error falls like h^(p+1).
    for (int p : {3, 5, 7}) {
        std::vector<double> hs, es;
        for (int n : {40, 56, 80, 112}) {
            std::vector<double> x, y;
            for (int i = 0; i <= n; ++i) x.push_back(10.0 + 20.0 * i / n), y.push_back(std::sin(x.back() / 3.0));
            const PhiInterpolant f(x, {y}, p);
            double worst = 0;
            for (double t = 15.0; t <= 25.0; t += 0.0123) {
                double v;
                f.evaluate(std::span<const double>(&t, 1), std::span<double>(&v, 1));
                worst = std::max(worst, std::fabs(v - std::sin(t / 3.0)));
            }
            hs.push_back(20.0 / n);
            es.push_back(worst);
        }
        EXPECT_NEAR(test::loglog_slope(hs, es), p + 1.0, 0.5) << "degree " << p;
    }
}

TEST(PhiInterpolant, PerOctaveIndexAgreesWithBinarySearch) {
    const auto g = octave_grid(0.01, 90.0, 32);
    std::vector<double> y;
    for (double x : g) y.push_back(std::log(x) * x * x);
    const PhiInterpolant fast(g, {y}, 5);
    EXPECT_TRUE(fast.per_octave());
    // The same nodes but one, nudged off the lattice, force the binary search.
    auto g2 = g;
    g2[100] = std::nextafter(g2[100], 0.0);
    const PhiInterpolant slow(g2, {y}, 5);
    EXPECT_FALSE(slow.per_octave());
    for (std::size_t i = 0; i + 1 < g.size(); ++i)
        if (i != 99 && i != 100)
            for (double t : {0.0, 0.37, 0.999}) {
                const double x = g[i] + t * (g[i + 1] - g[i]);
                double a, b;
                fast.evaluate(std::span<const double>(&x, 1), std::span<double>(&a, 1));
                slow.evaluate(std::span<const double>(&x, 1), std::span<double>(&b, 1));
                if (i + 6 < 99 || i > 106) {
                    EXPECT_NEAR(a, b, 1e-13 * std::fabs(a)) << x;
                }
            }
}

TEST(PhiInterpolant, MirrorsAboutNinetyDegrees) {
    // f even about 90: a grid ending at 90 keeps its interior accuracy in its last interval,
    // where a one-sided stencil (the same grid ending at 89) loses more than an order.
    auto f = [](double t) { return std::cos(0.2 * (t - 90.0)); };
    auto build = [&](double end) {
        std::vector<double> x, y;
        for (double t = 50.0; t <= end; t += 1.0) x.push_back(t), y.push_back(f(t));
        return PhiInterpolant(x, {y}, 7);
    };
    auto err = [&](const PhiInterpolant& p, double t) {
        double v;
        p.evaluate(std::span<const double>(&t, 1), std::span<double>(&v, 1));
        return std::fabs(v - f(t));
    };
    const auto to90 = build(90.0), to89 = build(89.0);
    const double interior = err(to90, 70.5);
    EXPECT_LT(err(to90, 89.5), 3 * interior);
    EXPECT_GT(err(to89, 88.5), 5 * err(to90, 88.5));  // measured: 8.6x
}

TEST(PhiInterpolant, NeverExtrapolates) {
    const auto g = octave_grid(0.5, 90.0, 32);
    const PhiInterpolant f(g, {std::vector<double>(g.size(), 1.0)}, 3);
    for (double bad : {0.49, 90.01, double(NAN)}) {
        double v;
        try {
            f.evaluate(std::span<const double>(&bad, 1), std::span<double>(&v, 1));
            FAIL() << bad;
        } catch (const BadInput& e) {
            EXPECT_EQ(e.key(), "phi_deg[0]");
            EXPECT_EQ(e.allowed(), "[0.5, 90] deg");
            EXPECT_NE(std::string(e.what()).find("is outside the allowed range [0.5, 90] deg; the table's grid: tables "
                                                 "are never extrapolated"),
                      std::string::npos)
                << e.what();
        }
    }
    EXPECT_THROW(PhiInterpolant(g, {std::vector<double>(3, 1.0)}, 3), Error);
    try {
        PhiInterpolant(g, {std::vector<double>(g.size(), 1.0)}, 0);
        FAIL() << "degree 0 accepted";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "degree");
        EXPECT_EQ(e.allowed(), "[1, 9]");
    }
}
