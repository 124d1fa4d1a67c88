#include "graspmap/core/bytes.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using graspmap::ByteReader;
using graspmap::ByteWriter;
using graspmap::InputError;

TEST(Bytes, FieldsReadBackBitForBitInTheirLittleEndianLayout) {
  ByteWriter w;
  w.put<std::uint32_t>(0x01020304u);
  w.put<double>(-0.1);
  w.put<std::int8_t>(-3);
  w.putText("mug");
  w.put<float>(std::numeric_limits<float>::denorm_min());
  // The layout is the formats' documented one: little-endian u32, then the f64's IEEE bytes, ...
  ASSERT_EQ(w.buf.size(), 4u + 8u + 1u + 4u + 3u + 4u);
  EXPECT_EQ(w.buf.substr(0, 4), std::string("\x04\x03\x02\x01", 4));
  EXPECT_EQ(w.buf.substr(13, 7), std::string("\x03\x00\x00\x00mug", 7));
  ByteReader r(w.buf, "f.bin");
  EXPECT_EQ(r.get<std::uint32_t>(), 0x01020304u);
  EXPECT_EQ(r.get<double>(), -0.1);
  EXPECT_EQ(r.get<std::int8_t>(), -3);
  EXPECT_EQ(r.text(16), "mug");
  EXPECT_EQ(r.get<float>(), std::numeric_limits<float>::denorm_min());
  EXPECT_EQ(r.left(), 0u);
  EXPECT_NO_THROW(r.expectEnd());
}

TEST(Bytes, AReadPastTheEndIsRefusedWithTheOffsetAndNothingIsConsumed) {
  const std::string bytes("\x01\x02\x03\x04\x05\x06", 6);
  ByteReader r(bytes.data(), 5, "f.bin: section X");  // the reader's end, not the string's
  EXPECT_EQ(r.get<std::uint32_t>(), 0x04030201u);
  EXPECT_THROW_MSG((void)r.get<std::uint16_t>(), InputError,
                   "f.bin: section X: truncated (2 bytes needed at offset 4, 1 left)");
  EXPECT_EQ(r.offset(), 4u);
  EXPECT_THROW_MSG(r.expectEnd(), InputError, "f.bin: section X: corrupted: 1 bytes after its fields");
  EXPECT_EQ(r.get<std::uint8_t>(), 5u);
  EXPECT_THROW_MSG(r.skip(1), InputError, "truncated");
}

TEST(Bytes, AnOverlongTextIsRefusedAsCorruptionBeforeItIsRead) {
  ByteWriter w;
  w.putText(std::string(40, 'a'));
  ByteReader r(w.buf, "f.bin");
  EXPECT_THROW_MSG((void)r.text(39), InputError, "f.bin: corrupted: a text field of 40 bytes (at most 39)");
  // A length that claims more than the file holds is truncation, not an allocation of 4 GiB.
  ByteWriter huge;
  huge.put<std::uint32_t>(0xffffffffu);
  ByteReader h(huge.buf, "g.bin");
  EXPECT_THROW_MSG((void)h.text(std::numeric_limits<std::uint32_t>::max()), InputError, "g.bin: truncated");
}
