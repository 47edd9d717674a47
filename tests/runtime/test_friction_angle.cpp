// The friction angle's domain and e = 1/sin(phi), (2.24).
#include <gtest/gtest.h>

#include <cmath>

#include "granflow/base/Error.hpp"
#include "granflow/model/FrictionAngle.hpp"

using namespace granflow;

TEST(FrictionAngle, NinetyDegreesIsExactlyEOne) { EXPECT_EQ(sin2_phi(90.0), 1.0); }

TEST(FrictionAngle, Sin2MatchesTheDefinition) {
    EXPECT_NEAR(sin2_phi(30.0), 0.25, 2.3e-16);  // a few ulp of sin at a rounded argument
    EXPECT_NEAR(sin2_phi(45.0), 0.5, 2.3e-16);
}

TEST(FrictionAngle, RefusesWithKeyValueAndRange) {
    try {
        check_phi(-2.0, "phi_deg");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("phi_deg = -2 is outside the allowed range [0.01, 90] deg"),
                  std::string::npos)
            << e.what();
    }
    for (double bad : {0.0, 0.0099, 90.001, double(NAN), double(INFINITY), -double(INFINITY)}) EXPECT_THROW(check_phi(bad), Error);
    for (double good : {0.01, 1.0, 90.0}) EXPECT_NO_THROW(check_phi(good));
}
