#include "graspmap/core/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

using graspmap::json::Array;
using graspmap::json::Object;
using graspmap::json::Value;

TEST(Json, ScalarsDumpInShortestFormAndStringsAreEscaped) {
  EXPECT_EQ(Value(nullptr).dump(), "null");
  EXPECT_EQ(Value(true).dump(), "true");
  EXPECT_EQ(Value(42).dump(), "42");
  EXPECT_EQ(Value(0.1).dump(), "0.1");  // shortest round-trip form
  EXPECT_EQ(Value(std::numeric_limits<double>::quiet_NaN()).dump(), "null");
  EXPECT_EQ(Value(std::string("a\"b\\c\n")).dump(), "\"a\\\"b\\\\c\\n\"");
}

TEST(Json, DumpedDoublesParseBackToTheSameValue) {
  for (double d : {1.0 / 3.0, 1e-300, 6.02214076e23, -0.000138120949, std::numbers::pi}) {
    EXPECT_EQ(std::strtod(Value(d).dump().c_str(), nullptr), d);
  }
}

TEST(Json, ObjectsKeepInsertionOrder) {
  const Value v = Object{{"z", 1}, {"a", Array{1, 2}}, {"m", Object{}}};
  EXPECT_EQ(v.dump(-1), "{\"z\":1,\"a\":[1, 2],\"m\":{}}");
}

// JSON is UTF-8: a name that is not (Latin-1 bytes, a cut sequence) becomes U+FFFD, never an
// invalid document; well-formed UTF-8 passes unchanged.
TEST(Json, StringsThatAreNotUtf8AreMadeValid) {
  EXPECT_EQ(Value(std::string("caf\xE9")).dump(-1), "\"caf\xEF\xBF\xBD\"");
  EXPECT_EQ(Value(std::string("\xC3")).dump(-1), "\"\xEF\xBF\xBD\"");
  EXPECT_EQ(Value(std::string("\xC0\xAF")).dump(-1), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");  // overlong '/'
  EXPECT_EQ(Value(std::string("caf\xC3\xA9 \xF0\x9F\x98\x80")).dump(-1), "\"caf\xC3\xA9 \xF0\x9F\x98\x80\"");
}
