#include "graspmap/core/shard.hpp"

#include <gtest/gtest.h>

#include <string>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {

std::string refusal(const std::string& text, const std::string& field = "--shard") {
  try {
    (void)parseShard(text, field);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST(Shard, ValidTextsGiveTheirIndexAndCount) {
  EXPECT_EQ(parseShard("2/5"), (Shard{2, 5}));
  EXPECT_EQ(parseShard("0/1"), (Shard{0, 1}));
  EXPECT_EQ(parseShard("0/5"), (Shard{0, 5}));
  EXPECT_EQ(parseShard("4/5"), (Shard{4, 5}));  // the last slice
  EXPECT_EQ(parseShard("99999/100000"), (Shard{99999, 100000}));
  EXPECT_EQ(parseShard("007/010"), (Shard{7, 10}));  // leading zeros are digits like any other
  // shardText reads back.
  for (const Shard s : {Shard{0, 1}, Shard{2, 5}, Shard{99999, 100000}}) EXPECT_EQ(parseShard(shardText(s)), s);
  EXPECT_EQ(shardText(Shard{2, 5}), "2/5");
}

TEST(Shard, ContainsTakesTheItemsOfItsSliceAndTheSlicesCoverEveryItemOnce) {
  for (std::size_t n = 1; n <= 7; ++n) {
    for (std::size_t item = 0; item < 50; ++item) {
      int owners = 0;
      for (std::size_t i = 0; i < n; ++i) owners += Shard{i, n}.contains(item) ? 1 : 0;
      EXPECT_EQ(owners, 1) << item << " of " << n;
      EXPECT_TRUE((Shard{item % n, n}.contains(item)));
    }
  }
}

TEST(Shard, OutOfRangeIndicesAndCountsAreRefused) {
  const std::string rule = "': expected I/N with integers 0 <= I < N <= 100000";
  EXPECT_EQ(refusal("5/5"), "--shard = '5/5" + rule);  // N/N
  EXPECT_EQ(refusal("6/5"), "--shard = '6/5" + rule);  // I > N
  EXPECT_EQ(refusal("0/0"), "--shard = '0/0" + rule);  // 0/N with N = 0
  EXPECT_EQ(refusal("1/0"), "--shard = '1/0" + rule);
  EXPECT_EQ(refusal("0/100001"), "--shard = '0/100001" + rule);
  EXPECT_EQ(refusal("-1/2"), "--shard = '-1/2" + rule);
  EXPECT_EQ(refusal("1/-2"), "--shard = '1/-2" + rule);
  // Beyond 64 bits: refused, not wrapped or clamped to a valid slice.
  EXPECT_EQ(refusal("18446744073709551617/3"), "--shard = '18446744073709551617/3" + rule);
  EXPECT_EQ(refusal("1/18446744073709551616"), "--shard = '1/18446744073709551616" + rule);
  EXPECT_EQ(refusal("0/4294967297"), "--shard = '0/4294967297" + rule);  // 2^32 + 1: no int truncation
}

TEST(Shard, TextThatIsNotTwoNumbersIsRefusedNamingTheField) {
  const std::string rule = "': expected I/N with integers 0 <= I < N <= 100000";
  for (const char* bad : {"",      "1",     "/",    "1/",   "/2",   "a/b",  "1/x",  "x/2",  "1/2/3", "1.0/2",
                          "1/2.0", "1e0/2", "+1/2", "1/+2", " 1/2", "1/2 ", "1 /2", "1/ 2", "0x1/2", "1\\2"}) {
    EXPECT_EQ(refusal(bad), "--shard = '" + std::string(bad) + rule) << bad;
  }
  EXPECT_EQ(refusal("1/x", "run.gphys: physics.shard"), "run.gphys: physics.shard = '1/x" + rule);
  // A control character is written as \xNN: the message cannot drive the terminal.
  EXPECT_EQ(refusal("1/2\x1b[2J"), "--shard = '1/2\\x1b[2J" + rule);
  EXPECT_EQ(refusal(std::string("1\0/2", 4)), "--shard = '1\\x00/2" + rule);
}
