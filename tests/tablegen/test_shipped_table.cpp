// The shipped table: covers at least [0.5, 90] deg, passes its cross-checks, and a fresh
// regeneration of some rows by its own provenance matches it.
#include <gtest/gtest.h>

#include <cmath>

#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/io/Hdf5File.hpp"
#include "granflow/averaging/TableVerify.hpp"

using namespace granflow;
using namespace granflow::tablegen;

TEST(ShippedTable, CoversTheRangeAndPassesItsCrossChecks) {
    const auto rep = verify_table(GRANFLOW_DEFAULT_TABLE, 4, 2);
    EXPECT_LE(rep.phi_min, 0.5);
    EXPECT_EQ(rep.phi_max, 90.0);
    EXPECT_EQ(rep.cubature_failures, 0u);
    EXPECT_LE(rep.max_rel_error_vs_exact, 1e-12);
    EXPECT_LE(rep.rel_tol, 1e-12);
    EXPECT_GE(rep.mc_samples, 1000000u);
    ASSERT_EQ(rep.regenerated.size(), 4u);
    for (const auto& r : rep.regenerated) {
        EXPECT_LE(r.cubature_mismatch, 1.0) << "phi = " << r.phi_deg;
        EXPECT_LE(r.montecarlo_mismatch, 1e-6) << "phi = " << r.phi_deg;
    }
    EXPECT_TRUE(rep.ok());
}

TEST(ShippedTable, StoredExactValuesMatchAFreshCarlsonEvaluation) {
    const Hdf5File f = Hdf5File::open_read(GRANFLOW_DEFAULT_TABLE);
    const auto phi = f.read_double("phi_deg");
    const auto A = f.read_double("exact_A"), D = f.read_double("exact_D");
    for (std::size_t i = 0; i < phi.size(); i += 37) {
        const auto e = exact_coefficients(phi[i]);
        EXPECT_NEAR(A[i], e.value.A, 1e-14 * e.value.A);
        EXPECT_NEAR(D[i], e.value.D, 1e-14 * e.value.D);
    }
}
