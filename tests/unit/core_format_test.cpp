// Numbers as text (core/format.hpp): the shortest round-trip form for messages and printed
// values, a rounded form for report tables.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene.hpp"

using bedwave::rounded;
using bedwave::shortest;

TEST(Format, ShortestRoundTrips) {
    EXPECT_EQ(shortest(0.062), "0.062");
    EXPECT_EQ(shortest(0.2), "0.2");
    EXPECT_EQ(shortest(0.25), "0.25");
    EXPECT_EQ(shortest(0.06199999999999999), "0.06199999999999999");  // another double
    EXPECT_EQ(shortest(0.1 + 0.2), "0.30000000000000004");
    EXPECT_EQ(shortest(2e5), "200000");
    EXPECT_EQ(shortest(55.0), "55");
    EXPECT_EQ(shortest(-0.36), "-0.36");
    EXPECT_EQ(shortest(1e-7), "1e-07");
    EXPECT_EQ(shortest(std::numeric_limits<double>::quiet_NaN()), "nan");
    EXPECT_EQ(shortest(std::numeric_limits<double>::infinity()), "inf");
    EXPECT_EQ(shortest(-std::numeric_limits<double>::infinity()), "-inf");
    for (double x : {0.1, 1.0 / 3.0, 7.192722130995228e-05, 5e-324, 1e300})
        EXPECT_EQ(std::strtod(shortest(x).c_str(), nullptr), x) << shortest(x);
}

TEST(Format, RoundedForTables) {
    EXPECT_EQ(rounded(0.123456, 4), "0.1235");
    EXPECT_EQ(rounded(123456.0, 4), "1.235e+05");
    EXPECT_EQ(rounded(0.5, 4), "0.5");
    EXPECT_EQ(rounded(std::nan(""), 4), "n/a");
    EXPECT_EQ(rounded(std::numeric_limits<double>::infinity(), 4), "n/a");
}

TEST(Format, SceneErrorsPrintTheValueAsWritten) {
    try {
        bedwave::parse_scene_string("[dem]\ndt_factor = 0.25\n");
        ADD_FAILURE() << "dt_factor 0.25 accepted";
    } catch (const bedwave::InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("0.25"), std::string::npos) << msg;
        EXPECT_EQ(msg.find("0.25000000000000001"), std::string::npos) << msg;
        EXPECT_NE(msg.find("0.2]"), std::string::npos)
            << msg;  // the bound, not 0.20000000000000001
    }
}

TEST(Format, ValueWithItsError) {
    EXPECT_EQ(bedwave::with_error(0.40654, 0.00306), "0.407 ± 0.003");
    EXPECT_EQ(bedwave::with_error(0.61056, 0.00146), "0.6106 ± 0.0015");
    EXPECT_EQ(bedwave::with_error(123.4, 12.0), "123 ± 12");
    EXPECT_EQ(bedwave::with_error(0.5, 0.25), "0.50 ± 0.25");
    EXPECT_EQ(bedwave::with_error(0.5, std::nan("")), "0.5 ± n/a");
    EXPECT_EQ(bedwave::with_error(std::nan(""), 0.1), "n/a");
}

// Rounded to the error in the cases a report meets (issue 14): errors of 10 and more round the
// value to tens or hundreds, an error that rounds up gains its digit, negative values and
// values smaller than their error keep the error's decimals, and no "-0".
TEST(Format, ValueRoundedToItsError) {
    EXPECT_EQ(bedwave::with_error(12345.0, 340.0), "12300 ± 300");
    EXPECT_EQ(bedwave::with_error(18.43, 0.61), "18.4 ± 0.6");
    EXPECT_EQ(bedwave::with_error(2.08, 0.0996), "2.08 ± 0.10");
    EXPECT_EQ(bedwave::with_error(0.4464, 0.00138), "0.4464 ± 0.0014");
    EXPECT_EQ(bedwave::with_error(-0.111, 0.009), "-0.111 ± 0.009");
    EXPECT_EQ(bedwave::with_error(0.0004, 0.03), "0.00 ± 0.03");
    EXPECT_EQ(bedwave::with_error(-0.0004, 0.03), "0.00 ± 0.03");
    EXPECT_EQ(bedwave::with_error(-0.0004, 0.021), "0.000 ± 0.021");
    EXPECT_EQ(bedwave::with_error(3.9, 0.3), "3.9 ± 0.3");
    EXPECT_EQ(bedwave::with_error(17.0, 14.0), "17 ± 14");
    EXPECT_EQ(bedwave::with_error(0.5, 0.0), "0.5 ± n/a");
}

// A flat profile's plateau (the homogenized sheared bed at du_x/dy = 0.7): every sample the
// same phi, a bootstrap sem of round-off. It printed "0.4401138597112369 ± 0.0000000000000005".
TEST(Format, AnErrorAtRoundOffKeepsSixDigits) {
    EXPECT_EQ(bedwave::with_error(0.4401138597112369, 5.0e-16), "0.440114 ± 5e-16");
    EXPECT_EQ(bedwave::with_error(-2.5, 1.0e-12), "-2.5 ± 1e-12");
    // Just above the bound the usual rule applies.
    EXPECT_EQ(bedwave::with_error(1.0, 2.0e-9), "1.0000000000 ± 0.0000000020");
}
