// SLCAN codec: encode/decode round trips over every frame shape, and the incremental decoder on
// garbage, truncated, overlong and noisy streams (counted, dropped, recovers at the next '\r').
#include "can/slcan_codec.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace sonoservo::can::slcan {
namespace {

std::string encode(const CanFrame& f) {
  std::array<char, kMaxLine> buf{};
  const std::size_t n = encode_frame(f, buf);
  return std::string(buf.data(), n);
}

/// Feeds `bytes` and returns the lines that came out.
std::vector<Line> feed(Decoder& d, std::string_view bytes) {
  std::vector<Line> lines;
  Line line;
  for (char c : bytes) {
    if (d.push(static_cast<std::uint8_t>(c), line)) lines.push_back(line);
  }
  return lines;
}

CanFrame make_frame(std::uint32_t id, bool extended, bool rtr, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.rtr = rtr;
  f.len = len;
  if (!rtr) {
    for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + 7 * i);
  }
  return f;
}

TEST(SlcanCodec, BitrateCodes) {
  EXPECT_EQ(bitrate_code(10'000), '0');
  EXPECT_EQ(bitrate_code(125'000), '4');
  EXPECT_EQ(bitrate_code(500'000), '6');
  EXPECT_EQ(bitrate_code(800'000), '7');
  EXPECT_EQ(bitrate_code(1'000'000), '8');
  EXPECT_FALSE(bitrate_code(83'333).has_value());
  EXPECT_FALSE(bitrate_code(0).has_value());
  for (char c = '0'; c <= '8'; ++c) {
    const auto rate = bitrate_of_code(c);
    ASSERT_TRUE(rate.has_value());
    EXPECT_EQ(bitrate_code(*rate), c);
  }
  EXPECT_FALSE(bitrate_of_code('9').has_value());
  EXPECT_FALSE(bitrate_of_code('A').has_value());
}

TEST(SlcanCodec, EncodesTheLawicelForms) {
  EXPECT_EQ(encode(make_frame(0x123, false, false, 0)), "t1230\r");
  CanFrame f = make_frame(0x7FF, false, false, 2);
  f.data = {0xDE, 0xAD};
  EXPECT_EQ(encode(f), "t7FF2DEAD\r");
  EXPECT_EQ(encode(make_frame(0x1ABCDEF0, true, false, 0)), "T1ABCDEF00\r");
  EXPECT_EQ(encode(make_frame(0x12, true, true, 4)), "R000000124\r");
  EXPECT_EQ(encode(make_frame(0x80, false, true, 8)), "r0808\r");
  std::array<char, kMaxLine> buf{};
  const std::size_t n = encode_frame(make_frame(0x123, false, false, 1), 60001, buf);
  EXPECT_EQ(std::string(buf.data(), n), "t1231A00001\r");  // timestamp modulo 60000 ms
  // Longest line fits kMaxLine exactly.
  EXPECT_EQ(encode_frame(make_frame(0x1FFFFFFF, true, false, 8), 59999, buf), kMaxLine);
}

TEST(SlcanCodec, RefusesInvalidAndErrorFrames) {
  std::array<char, kMaxLine> buf{};
  EXPECT_EQ(encode_frame(make_frame(0x800, false, false, 0), buf), 0U);
  EXPECT_EQ(encode_frame(make_frame(0x2000'0000, true, false, 0), buf), 0U);
  CanFrame f = make_frame(1, false, false, 0);
  f.len = 9;
  EXPECT_EQ(encode_frame(f, buf), 0U);
  f.len = 0;
  f.error = true;
  EXPECT_EQ(encode_frame(f, buf), 0U);
}

TEST(SlcanCodec, RoundTripEveryShape) {
  const std::uint32_t std_ids[] = {0, 1, 0x123, 0x7FF};
  const std::uint32_t ext_ids[] = {0, 0x800, 0x1234'5678, 0x1FFF'FFFF};
  Decoder d;
  int checked = 0;
  for (bool extended : {false, true}) {
    for (bool rtr : {false, true}) {
      for (std::uint32_t id : extended ? std::span<const std::uint32_t>(ext_ids)
                                       : std::span<const std::uint32_t>(std_ids)) {
        for (std::uint8_t len = 0; len <= 8; ++len) {
          for (bool with_ts : {false, true}) {
            const CanFrame f = make_frame(id, extended, rtr, len);
            std::array<char, kMaxLine> buf{};
            const std::uint16_t ts = static_cast<std::uint16_t>(id % 60000U);
            const std::size_t n = with_ts ? encode_frame(f, ts, buf) : encode_frame(f, buf);
            ASSERT_GT(n, 0U);
            ASSERT_EQ(buf[n - 1], '\r');
            Line line;
            ASSERT_TRUE(decode_line(std::span<const char>(buf.data(), n - 1), line));
            EXPECT_EQ(line.kind, LineKind::kFrame);
            EXPECT_EQ(line.frame, f);
            EXPECT_EQ(line.has_timestamp, with_ts);
            if (with_ts) {
              EXPECT_EQ(line.timestamp_ms, ts);
            }
            const auto lines = feed(d, std::string_view(buf.data(), n));
            ASSERT_EQ(lines.size(), 1U);
            EXPECT_EQ(lines[0].frame, f);
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 2 * 2 * 4 * 9 * 2);
  EXPECT_EQ(d.counters().malformed, 0U);
  EXPECT_EQ(d.counters().lines, static_cast<std::uint64_t>(checked));
}

TEST(SlcanCodec, LowercaseHexDecodes) {
  Line line;
  ASSERT_TRUE(decode_line(std::string_view("t7ff2deAd"), line));
  EXPECT_EQ(line.frame.id, 0x7FFU);
  EXPECT_EQ(line.frame.data[0], 0xDE);
  EXPECT_EQ(line.frame.data[1], 0xAD);
  ASSERT_TRUE(decode_line(std::string_view("T1abcdef01ff"), line));
  EXPECT_EQ(line.frame.id, 0x1ABCDEF0U);
  EXPECT_TRUE(line.frame.extended);
  EXPECT_EQ(line.frame.data[0], 0xFF);
}

TEST(SlcanCodec, RepliesAndStatus) {
  Decoder d;
  const auto lines = feed(d, "\r\x07z\rZ\rF84\rV1013\rNA1B2\rf\r");
  ASSERT_EQ(lines.size(), 8U);
  EXPECT_EQ(lines[0].kind, LineKind::kOk);
  EXPECT_EQ(lines[1].kind, LineKind::kError);
  EXPECT_EQ(lines[2].kind, LineKind::kTxQueued);
  EXPECT_EQ(lines[3].kind, LineKind::kTxQueued);
  EXPECT_EQ(lines[4].kind, LineKind::kStatus);
  EXPECT_EQ(lines[4].status, 0x84);
  EXPECT_EQ(lines[5].kind, LineKind::kCommand);
  EXPECT_EQ(std::string(lines[5].text.data(), lines[5].text_size), "V1013");
  EXPECT_EQ(lines[6].kind, LineKind::kCommand);
  EXPECT_EQ(std::string(lines[6].text.data(), lines[6].text_size), "NA1B2");
  EXPECT_EQ(lines[7].kind, LineKind::kCommand);  // "f": a command line too
  // "F" with bad hex is malformed.
  Line line;
  EXPECT_FALSE(decode_line(std::string_view("FZZ"), line));
  EXPECT_TRUE(decode_line(std::string_view("f"), line));
  EXPECT_EQ(line.kind, LineKind::kCommand);
}

TEST(SlcanCodec, MalformedFramesAreRefused) {
  const char* bad[] = {
      "t",
      "t12",
      "t1231",
      "t123",
      "t12319",
      "t1239"
      "0011223344556677",
      "t800"
      "0",
      "tG230",
      "t1232AB",
      "t1232ABCDE",
      "t1231AB12",
      "T123456780A",
      "T2000000000",
      "T1234567",
      "r1239",
      "r123112",
      "t1230123",
      "1234",
      "#t1230",
      "t123 0",
      "t1230\x01",
      "T12345678",
  };
  for (const char* s : bad) {
    Line line;
    EXPECT_FALSE(decode_line(std::string_view(s), line)) << s;
  }
}

TEST(SlcanCodec, DecoderDropsMalformedAndRecovers) {
  Decoder d;
  auto lines = feed(d, "t12\rxyz\r123\rt1230\r");
  // "t12": malformed frame; "xyz": a command (starts with a letter); "123": malformed.
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_EQ(lines[0].kind, LineKind::kCommand);
  EXPECT_EQ(lines[1].kind, LineKind::kFrame);
  EXPECT_EQ(d.counters().malformed, 2U);
}

TEST(SlcanCodec, CrLfLineEndsAreHarmless) {
  Decoder d;
  const auto lines = feed(d, "t1230\r\nt1231AA\r\n\r\n");
  ASSERT_EQ(lines.size(), 3U);
  EXPECT_EQ(lines[0].kind, LineKind::kFrame);
  EXPECT_EQ(lines[1].kind, LineKind::kFrame);
  EXPECT_EQ(lines[2].kind, LineKind::kOk);
  EXPECT_EQ(d.counters().malformed, 0U);
  EXPECT_EQ(d.counters().noise, 0U);
}

TEST(SlcanCodec, BelIsALineByItselfAndCutsAPartialLine) {
  Decoder d;
  const auto lines = feed(d, "t12\x07t1230\r");
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_EQ(lines[0].kind, LineKind::kError);
  EXPECT_EQ(lines[1].kind, LineKind::kFrame);
  EXPECT_EQ(d.counters().malformed, 1U);
}

TEST(SlcanCodec, OverlongLinesAreDroppedUpToTheNextCr) {
  Decoder d;
  const std::string longline(200, 'A');
  const auto lines = feed(d, longline + "\r" + "t1230\r");
  ASSERT_EQ(lines.size(), 1U);
  EXPECT_EQ(lines[0].frame.id, 0x123U);
  EXPECT_EQ(d.counters().overlong, 1U);
  // A line of exactly kMaxLine - 1 characters is still a line; one more is overlong.
  Decoder e;
  std::string max_frame = "T1FFFFFFF8";
  max_frame.append(16, '0');
  max_frame += "1234";
  ASSERT_EQ(max_frame.size(), kMaxLine - 1);
  EXPECT_EQ(feed(e, max_frame + "\r").size(), 1U);
  EXPECT_EQ(feed(e, max_frame + "0\r").size(), 0U);
  EXPECT_EQ(e.counters().overlong, 1U);
}

TEST(SlcanCodec, NoiseBytesAreCountedAndDropped) {
  Decoder d;
  std::string noise;
  for (int b = 0; b < 256; ++b) {
    if (b != '\r' && b != 0x07 && (b < 0x20 || b > 0x7E) && b != '\n') {
      noise.push_back(static_cast<char>(b));
    }
  }
  const auto lines = feed(d, noise + "t1230\r");
  ASSERT_EQ(lines.size(), 1U);
  EXPECT_EQ(d.counters().noise, noise.size());
  // Noise inside a line spoils that line only.
  const auto more = feed(d,
                         "t12\x80"
                         "30\rt1230\r");
  ASSERT_EQ(more.size(), 1U);
  EXPECT_EQ(d.counters().malformed, 1U);
}

TEST(SlcanCodec, ResetForgetsAPartialLine) {
  Decoder d;
  EXPECT_TRUE(feed(d, "t12").empty());
  d.reset();
  const auto lines = feed(d, "t1230\r");
  ASSERT_EQ(lines.size(), 1U);
  EXPECT_EQ(d.counters().malformed, 0U);
}

/// Random byte streams (seed printed) with valid frames interleaved: the decoder never returns
/// a frame that was not sent, and every frame after a '\r' boundary comes through.
TEST(SlcanCodec, SeededRandomNoiseNeverYieldsBogusFramesAndRecovers) {
  // SONOSERVO_SLCAN_SEED=<n> replays a run.
  const char* fixed = std::getenv("SONOSERVO_SLCAN_SEED");
  const std::uint32_t seed = fixed != nullptr
                                 ? static_cast<std::uint32_t>(std::strtoul(fixed, nullptr, 10))
                                 : std::random_device{}();
  std::printf("SlcanCodec random noise seed: %u (SONOSERVO_SLCAN_SEED to replay)\n", seed);
  std::mt19937 rng(seed);
  for (int round = 0; round < 200; ++round) {
    Decoder d;
    std::string stream;
    const int garbage = static_cast<int>(rng() % 200);
    for (int i = 0; i < garbage; ++i) stream.push_back(static_cast<char>(rng() & 0xFF));
    const CanFrame sent =
        make_frame(rng() % 0x800, false, false, static_cast<std::uint8_t>(rng() % 9));
    stream += '\r';
    stream += encode(sent);
    std::vector<Line> lines = feed(d, stream);
    ASSERT_FALSE(lines.empty()) << "seed " << seed << " round " << round;
    EXPECT_EQ(lines.back().kind, LineKind::kFrame) << "seed " << seed;
    EXPECT_EQ(lines.back().frame, sent) << "seed " << seed;
    for (const Line& l : lines) {
      if (l.kind == LineKind::kFrame) {
        EXPECT_TRUE(valid(l.frame)) << "seed " << seed;
      }
    }
  }
}

}  // namespace
}  // namespace sonoservo::can::slcan
