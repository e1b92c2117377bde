// candump -l lines: the exact text for each frame shape, and parse(format(x)) == x.
#include "can/candump_format.hpp"

#include <gtest/gtest.h>

#include <string>

namespace sonoservo::can::candump {
namespace {

constexpr std::int64_t kT = 1'700'000'000'123'456'000;  // 1700000000.123456 s

std::string line_of(std::int64_t t, const CanFrame& f, std::string_view iface = "can0") {
  std::array<char, kMaxLine> buf{};
  const std::size_t n = format(t, iface, f, buf);
  return std::string(buf.data(), n);
}

CanFrame data_frame(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

TEST(CandumpFormat, Lines) {
  EXPECT_EQ(line_of(kT, data_frame(0x123, false, {0xDE, 0xAD, 0xBE, 0xEF})),
            "(1700000000.123456) can0 123#DEADBEEF\n");
  EXPECT_EQ(line_of(kT, data_frame(0x5, false, {})), "(1700000000.123456) can0 005#\n");
  EXPECT_EQ(line_of(kT, data_frame(0x1234567, true, {0x01})),
            "(1700000000.123456) can0 01234567#01\n");
  CanFrame r;
  r.id = 0x701;
  r.rtr = true;
  EXPECT_EQ(line_of(kT, r), "(1700000000.123456) can0 701#R\n");
  r.len = 5;
  EXPECT_EQ(line_of(kT, r), "(1700000000.123456) can0 701#R5\n");
  CanFrame e;
  e.error = true;
  e.id = 0x040;
  e.len = 8;
  e.data[6] = 0xFF;
  EXPECT_EQ(line_of(kT, e), "(1700000000.123456) can0 20000040#000000000000FF00\n");
  EXPECT_EQ(line_of(999'000, data_frame(1, false, {}), "vcan0"),
            "(0000000000.000999) vcan0 001#\n");
}

TEST(CandumpFormat, RefusesBadInput) {
  std::array<char, kMaxLine> buf{};
  EXPECT_EQ(format(-1, "can0", CanFrame{}, buf), 0U);
  EXPECT_EQ(format(0, "", CanFrame{}, buf), 0U);
  EXPECT_EQ(format(0, "a_very_long_name0", CanFrame{}, buf), 0U);
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(format(0, "can0", f, buf), 0U);
}

TEST(CandumpFormat, LongestLineFits) {
  CanFrame f = data_frame(0x1FFFFFFF, true, {1, 2, 3, 4, 5, 6, 7, 8});
  std::array<char, kMaxLine> buf{};
  const std::size_t n = format(INT64_MAX, "abcdefghijklmno", f, buf);
  EXPECT_GT(n, 0U);
  EXPECT_LE(n, kMaxLine);
}

TEST(CandumpFormat, RoundTrip) {
  std::vector<CanFrame> frames;
  for (std::uint8_t len = 0; len <= 8; ++len) {
    CanFrame f;
    f.id = 0x100U + len;
    f.len = len;
    for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(i * 37);
    frames.push_back(f);
    f.extended = true;
    f.id = 0x1FFF0000U + len;
    frames.push_back(f);
    CanFrame r;
    r.rtr = true;
    r.len = len;
    r.id = 0x7F0U + len;
    frames.push_back(r);
  }
  CanFrame e;
  e.error = true;
  e.id = 0x004 | 0x200;
  e.len = 8;
  e.data = {0, 0x20, 0, 0, 0, 0, 130, 5};
  frames.push_back(e);
  std::int64_t t = kT;
  for (const CanFrame& f : frames) {
    const std::string s = line_of(t, f, "can1");
    Record rec;
    ASSERT_EQ(parse(s, rec), ParseError::kNone) << s;
    EXPECT_EQ(rec.frame, f) << s;
    EXPECT_EQ(rec.time_ns, t) << s;
    EXPECT_STREQ(rec.interface.data(), "can1");
    t += 1'000'001'000;
  }
}

TEST(CandumpFormat, ParsesCanplayerVariants) {
  Record rec;
  ASSERT_EQ(parse("(1.000001) can0 123#de.ad.be.ef\r\n", rec), ParseError::kNone);
  EXPECT_EQ(rec.frame.len, 4);
  EXPECT_EQ(rec.frame.data[0], 0xDE);
  EXPECT_EQ(rec.time_ns, 1'000'001'000);
  ASSERT_EQ(parse("(1.000001) can0 123#r", rec), ParseError::kNone);
  EXPECT_TRUE(rec.frame.rtr);
}

TEST(CandumpFormat, ParseErrors) {
  Record rec;
  EXPECT_EQ(parse("", rec), ParseError::kTimestamp);
  EXPECT_EQ(parse("1.000000 can0 123#", rec), ParseError::kTimestamp);
  EXPECT_EQ(parse("(1.0001) can0 123#", rec), ParseError::kTimestamp);
  EXPECT_EQ(parse("(1.0000001) can0 123#", rec), ParseError::kTimestamp);
  EXPECT_EQ(parse("(x.000000) can0 123#", rec), ParseError::kTimestamp);
  EXPECT_EQ(parse("(1.000000)can0 123#", rec), ParseError::kInterface);
  EXPECT_EQ(parse("(1.000000) can0", rec), ParseError::kInterface);
  EXPECT_EQ(parse("(1.000000) abcdefghijklmnop 123#", rec), ParseError::kInterface);
  EXPECT_EQ(parse("(1.000000) can0 12#", rec), ParseError::kId);
  EXPECT_EQ(parse("(1.000000) can0 1234#", rec), ParseError::kId);
  EXPECT_EQ(parse("(1.000000) can0 123456789#", rec), ParseError::kId);
  EXPECT_EQ(parse("(1.000000) can0 12345678", rec), ParseError::kSeparator);
  EXPECT_EQ(parse("(1.000000) can0 123##0112233", rec), ParseError::kSeparator);
  EXPECT_EQ(parse("(1.000000) can0 123#ABC", rec), ParseError::kData);
  EXPECT_EQ(parse("(1.000000) can0 123#GG", rec), ParseError::kData);
  EXPECT_EQ(parse("(1.000000) can0 123#001122334455667788", rec), ParseError::kData);
  EXPECT_EQ(parse("(1.000000) can0 123#R9", rec), ParseError::kData);
  EXPECT_EQ(parse("(1.000000) can0 123#R12", rec), ParseError::kData);
  EXPECT_NE(std::string(parse_error_text(ParseError::kSeparator)).find("CAN FD"),
            std::string::npos);
}

}  // namespace
}  // namespace sonoservo::can::candump
