#include "graspmap/core/format.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

using graspmap::numberText;

TEST(Format, ShortestTextThatReadsBackTheSameDouble) {
  EXPECT_EQ(numberText(1e-9), "1e-09");
  EXPECT_EQ(numberText(0.3), "0.3");
  EXPECT_EQ(numberText(0.002), "0.002");
  EXPECT_EQ(numberText(-2.5), "-2.5");
  EXPECT_EQ(numberText(1e30), "1e+30");
  EXPECT_EQ(numberText(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(numberText(-std::numeric_limits<double>::infinity()), "-inf");
  // Round trip on awkward values: the text parses back to the same bits.
  for (const double v : {0.1 + 0.2, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, 0.029999999999999999, -0.0}) {
    const std::string t = numberText(v);
    EXPECT_EQ(std::strtod(t.c_str(), nullptr), v) << t;
    EXPECT_LE(t.size(), 24u) << t;
  }
}
