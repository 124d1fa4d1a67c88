#include "graspmap/io/contacts_csv.hpp"

#include <gtest/gtest.h>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using graspmap::InputError;
using graspmap::io::parseContactsCsv;

TEST(ContactsCsv, NormalsAreNormalisedAndBlankLinesSkipped) {
  const auto cs = parseContactsCsv("x,y,z,nx,ny,nz\r\n0.1,0,0,2,0,0\n\n-0.1, 0, 0, -1, 0, 0\n", "c.csv");
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_DOUBLE_EQ(cs[0].position.x(), 0.1);
  EXPECT_DOUBLE_EQ(cs[0].normal.x(), 1.0);
  EXPECT_DOUBLE_EQ(cs[1].normal.x(), -1.0);
}

TEST(ContactsCsv, MalformedFilesAreRefusedWithTheLine) {
  EXPECT_THROW_MSG(parseContactsCsv("", "e.csv"), InputError, "e.csv: empty contact file");
  EXPECT_THROW_MSG(parseContactsCsv("x,y,z,nx,ny,nz\n", "h.csv"), InputError, "no contacts after the header");
  // Without its header the first contact would be lost: refused instead.
  EXPECT_THROW_MSG(parseContactsCsv("0.1,0,0,1,0,0\n-0.1,0,0,-1,0,0\n", "nohead.csv"), InputError,
                   "nohead.csv:1: the first line is data, not a header");
  EXPECT_THROW_MSG(parseContactsCsv("h\n1,2,3,0,0\n", "s.csv"), InputError, "s.csv:2: expected 6 values");
  EXPECT_THROW_MSG(parseContactsCsv("h\n1,2,a,0,0,1\n", "a.csv"), InputError, "a.csv:2: 'a' is not a number");
  EXPECT_THROW_MSG(parseContactsCsv("h\n1,2,3x,0,0,1\n", "b.csv"), InputError, "'3x' is not a number");
  EXPECT_THROW_MSG(parseContactsCsv("h\n1,2,nan,0,0,1\n", "n.csv"), InputError, "n.csv:2: non-finite");
  EXPECT_THROW_MSG(parseContactsCsv("h\n0,0,0,1,0,0\n1,2,3,0,0,0\n", "z.csv"), InputError, "z.csv:3: zero normal");
}
