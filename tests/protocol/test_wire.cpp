#include "sonoservo/protocol/wire.hpp"

#include <gtest/gtest.h>

#include <array>

namespace sonoservo::protocol {
namespace {

TEST(Wire, WritesLittleEndian) {
  std::array<std::uint8_t, 19> buf{};
  Writer w(buf);
  w.u8(0x01);
  w.u16(0x0302);
  w.u32(0x07060504);
  w.u64(0x0F0E0D0C0B0A0908ULL);
  w.f32(1.0F);  // 0x3F800000
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w.size(), 19U);
  for (std::uint8_t i = 0; i < 15; ++i) EXPECT_EQ(buf[i], i + 1) << "byte " << int(i);
  EXPECT_EQ(buf[15], 0x00);
  EXPECT_EQ(buf[18], 0x3F);
}

TEST(Wire, ReaderReadsBack) {
  std::array<std::uint8_t, 23> buf{};
  Writer w(buf);
  w.i16(-2);
  w.i64(-123456789012345LL);
  w.f32(-0.5F);
  w.u64(42);
  w.u8(9);
  ASSERT_TRUE(w.ok());
  Reader r(buf);
  EXPECT_EQ(r.i16(), -2);
  EXPECT_EQ(r.i64(), -123456789012345LL);
  EXPECT_EQ(r.f32(), -0.5F);
  EXPECT_EQ(r.u64(), 42U);
  EXPECT_EQ(r.u8(), 9);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.remaining(), 0U);
}

TEST(Wire, WriterRefusesOverflowAndKeepsBufferIntact) {
  std::array<std::uint8_t, 4> buf{0xAA, 0xAA, 0xAA, 0xAA};
  Writer w(std::span(buf.data(), 3));
  w.u16(0x1234);
  w.u16(0x5678);  // does not fit
  EXPECT_FALSE(w.ok());
  EXPECT_EQ(w.size(), 2U);
  EXPECT_EQ(buf[2], 0xAA);
  EXPECT_EQ(buf[3], 0xAA);
}

TEST(Wire, ReaderUnderflowYieldsZeroAndNotOk) {
  std::array<std::uint8_t, 3> buf{1, 2, 3};
  Reader r(buf);
  EXPECT_EQ(r.u16(), 0x0201);
  EXPECT_EQ(r.u32(), 0U);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.u8(), 0);  // stays failed
}

}  // namespace
}  // namespace sonoservo::protocol
