// The closure along e_xy (runtime ShearClosure, issue 13): its inverse m(h) against the table's own
// m_of_deficit (a second implementation: a safeguarded secant), from any starting guess and up to
// 1e-9 of yield; its slopes against central differences; its small-m limit against Carlson's A
// and D (B = D - 6 A m^2 + O(m^4), not the paper's D - 4 A m^2); the simple-shear balance against
// the direct cubature of `tablegen balance`; first order against its closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/base/Error.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/tables/FullAverageTable.hpp"
#include "granflow/closures/ShearClosure.hpp"

using namespace granflow;

namespace {

const FullAverageTable& table() {
    static const FullAverageTable t = FullAverageTable::load(GRANFLOW_DEFAULT_FULL_TABLE);
    return t;
}

ShearClosure full(double phi) {
    const auto c = exact_coefficients(phi).value;
    return ShearClosure::full(table().slice(phi), c.A, c.D);
}

}  // namespace

TEST(ShearClosure, TheInverseIsTheTablesFromAnyGuessUpToYield) {
    for (double phi : {0.5, 20.0, 90.0}) {
        const ShearClosure sc = full(phi);
        const double s = std::sin(phi * std::numbers::pi / 180);
        for (double rel : {1e-9, 1e-6, 1e-4, 1e-2, 0.3, 0.9, 0.999}) {  // the deficit over sin(phi)
            // The deficit h itself stands for (s - h rounds): what the closure can know of it.
            const double h = s - rel * s, want = table().m_of_deficit(phi, s - h);
            for (double guess : {0.0, 1e-6, 0.5 * want, 2 * want, 1e6}) {
                const ShearPoint p = sc.at_ratio(h, guess);
                EXPECT_NEAR(p.m / want, 1.0, 1e-11) << phi << " " << rel << " " << guess;
                const ShearPoint q = sc.at_ratio(-h, guess);
                EXPECT_EQ(q.m, -p.m);
                EXPECT_EQ(q.B, p.B);
            }
        }
    }
}

TEST(ShearClosure, SlopesAgreeWithCentralDifferences) {
    const ShearClosure sc = full(20);
    for (double m : {0.01, 0.5, 2.11, 30.0, 156.0, 1e4}) {
        const ShearPoint p = sc.at_m(m);
        const double dm = 1e-3 * m, hp = sc.at_m(m + dm).h, hm = sc.at_m(m - dm).h;
        EXPECT_NEAR(p.dm_dh * (hp - hm) / (2 * dm), 1.0, 1e-5) << m;
        const double dB = (sc.at_m(m + dm).B - sc.at_m(m - dm).B) / (hp - hm);
        EXPECT_NEAR(p.dB_dh / dB, 1.0, 1e-5) << m;
    }
}

TEST(ShearClosure, SmallMeanLimitIsSixAmSquaredNotFour) {
    // E_Delta = D + 2 A m^2 + O(m^4) and H_xy = 2 A m + O(m^3): B = D - 6 A m^2 + O(m^4).
    for (double phi : {5.0, 20.0, 60.0}) {
        const auto c = exact_coefficients(phi).value;
        const ShearClosure sc = full(phi);
        for (double m : {1e-3, 1e-2}) {
            const ShearPoint p = sc.at_m(m);
            EXPECT_NEAR(p.h / (2 * c.A * m), 1.0, 20 * m * m) << phi;
            EXPECT_NEAR((c.D - p.B) / (6 * c.A * m * m), 1.0, 30 * m * m + 1e-6) << phi << " " << m;
        }
    }
}

TEST(ShearClosure, SimpleShearIsTheDirectCubaturesBalance) {
    // `tablegen balance --phi 20` (direct cubature): m = 2.1108623643225175 +- 7e-14, ratio 0.24280737792507565.
    const ShearClosure sc = full(20);
    EXPECT_NEAR(sc.simple_shear_m(), 2.1108623643225175, 1e-10);
    EXPECT_NEAR(sc.simple_shear_ratio(), 0.24280737792507565, 1e-11);
    EXPECT_NEAR(sc.at_m(sc.simple_shear_m()).B, 0.0, 1e-12);
}

TEST(ShearClosure, FirstOrderIsThePapersClosure) {
    const auto c = exact_coefficients(20).value;
    const ShearClosure sc = ShearClosure::first_order(c.A, c.D);
    EXPECT_FALSE(sc.is_full());
    EXPECT_TRUE(std::isinf(sc.yield_ratio()));
    const ShearPoint p = sc.at_ratio(0.3);
    EXPECT_DOUBLE_EQ(p.m, 0.3 / (2 * c.A));
    EXPECT_DOUBLE_EQ(p.B, c.D - 0.09 / c.A);
    EXPECT_DOUBLE_EQ(sc.simple_shear_ratio(), std::sqrt(c.A * c.D));
    EXPECT_THROW(full(20).at_ratio(std::sin(20 * std::numbers::pi / 180)), BadInput);
}
