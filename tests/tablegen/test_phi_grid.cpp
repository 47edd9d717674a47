// Grids of phi for tables: uniform, per-octave graded, and explicit lists, with their errors.
#include <gtest/gtest.h>

#include <cmath>

#include "granflow/base/Error.hpp"
#include "granflow/tables/TableSchema.hpp"
#include "granflow/averaging/PhiGrid.hpp"

using namespace granflow;
using namespace granflow::tablegen;

TEST(PhiGrid, UniformIncludesBothEnds) {
    const auto g = uniform_grid(0.5, 90.0, 0.5);
    ASSERT_EQ(g.size(), 180u);
    EXPECT_EQ(g.front(), 0.5);
    EXPECT_EQ(g.back(), 90.0);
    for (std::size_t i = 1; i < g.size(); ++i) EXPECT_NEAR(g[i] - g[i - 1], 0.5, 1e-12);
}

TEST(PhiGrid, PerOctaveHasConstantRelativeSpacing) {
    const auto g = per_octave_grid(0.01, 90.0, 32);
    EXPECT_EQ(g.back(), 90.0);  // 90 = 64 (1 + 13/32)
    EXPECT_EQ(g.front(), 0.01);  // the ends are the requested angles
    EXPECT_EQ(g[1], 0.0078125 * (1 + 9.0 / 32));
    for (std::size_t i = 2; i + 1 < g.size(); ++i) {
        const double r = (g[i] - g[i - 1]) / g[i - 1];
        EXPECT_GT(r, 1.0 / 64 - 1e-15);
        EXPECT_LE(r, 1.0 / 32 + 1e-15);
        // Every node is exactly 2^k (1 + j/32).
        int k;
        const double m = std::frexp(g[i], &k) * 2;  // in [1, 2)
        EXPECT_EQ(std::fmod((m - 1) * 32, 1.0), 0.0);
    }
}

TEST(PhiGrid, ListsMustBeNumbersInRangeAndIncreasing) {
    EXPECT_EQ(parse_phi_list("1, 2.5,90").size(), 3u);
    for (const char* bad : {"1,abc", "1,,2", "0,1", "5,3", "1,91", "nan", ""}) EXPECT_THROW(parse_phi_list(bad), Error) << bad;
    try {
        parse_phi_list("1,abc");
        FAIL() << "accepted";
    } catch (const BadInput& e) {
        EXPECT_EQ(e.key(), "phi_deg");
        EXPECT_NE(std::string(e.what()).find("phi_deg = '1,abc' has an entry 'abc' that is not a number"),
                  std::string::npos)
            << e.what();
    }
}

TEST(PhiGrid, RefusesBadRanges) {
    EXPECT_THROW(uniform_grid(10, 5, 1), Error);
    EXPECT_THROW(uniform_grid(0, 5, 1), Error);
    EXPECT_THROW(uniform_grid(1, 5, 0), Error);
    EXPECT_THROW(uniform_grid(1, 5, -1), Error);
    EXPECT_THROW(uniform_grid(1, 90, 1e-6), Error);
    EXPECT_THROW(uniform_grid(1, 2, 5), Error);    // larger than the range
    EXPECT_THROW(uniform_grid(1, 2, 0.3), Error);  // would miss phi_max
    EXPECT_THROW(uniform_grid(1, 2, NAN), Error);
    EXPECT_THROW(per_octave_grid(1, 90, 0), Error);
    try {
        per_octave_grid(1, 95, 8);
        FAIL() << "accepted";
    } catch (const BadInput& e) {  // the library's parameter; tablegen reports it as --phi-max
        EXPECT_EQ(e.key(), "phi_max");
        EXPECT_EQ(e.value(), "95");
    }
}

TEST(PhiGrid, TheReadersCheckEveryGridByTheSameRule) {
    // tablegen's grids are the schema's nodes, which the loader and verify check a table by.
    const auto octave = per_octave_grid(0.01, 90.0, 32);
    EXPECT_EQ(octave, schema::per_octave_nodes(0.01, 90.0, 32));
    EXPECT_EQ(octave.size(), 422u);  // the shipped table's
    const auto uniform = uniform_grid(0.5, 90.0, 0.5);
    schema::GridDescription g{schema::kGridKindUniform, 0.5, 90.0, 180, 0, 0.5};
    EXPECT_NO_THROW(schema::check_grid("u.h5", uniform, g));
    schema::GridDescription o{schema::kGridKindPerOctave, 0.01, 90.0, 422, 32, 0};
    EXPECT_NO_THROW(schema::check_grid("o.h5", octave, o));
    auto moved = octave;
    moved[200] = std::nextafter(moved[200], 90.0);  // one ulp is a moved node
    try {
        schema::check_grid("o.h5", moved, o);
        ADD_FAILURE() << "a moved node passed";
    } catch (const BadTable& e) {
        EXPECT_NE(e.problem().find("dataset 'phi_deg'[200] = "), std::string::npos) << e.what();
        EXPECT_NE(e.problem().find("(a moved node)"), std::string::npos) << e.what();
    }
    g.step = 0.25;  // twice the nodes
    EXPECT_THROW(schema::check_grid("u.h5", uniform, g), BadTable);
    // A list is its own description: ends and count only.
    schema::GridDescription l{schema::kGridKindList, 1, 3, 3, 0, 0};
    EXPECT_NO_THROW(schema::check_grid("l.h5", {1, 2.5, 3}, l));
    l.n_phi = 4;
    EXPECT_THROW(schema::check_grid("l.h5", {1, 2.5, 3}, l), BadTable);
}
