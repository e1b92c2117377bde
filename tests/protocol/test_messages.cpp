#include "sonoservo/protocol/messages.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

namespace sonoservo::protocol {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

CodecResult encode(const Message& m, std::size_t& n) {
  std::array<std::uint8_t, kMaxPayload> buf{};
  return encode_payload(m, buf, n);
}

TEST(Messages, GoalFrameIs64Bytes) {
  Goal g;
  g.has_orientation = true;
  g.orientation_wxyz = {0.5F, 0.5F, 0.5F, 0.5F};
  g.speed_limit_mm_s = 100.F;
  std::size_t n = 0;
  ASSERT_TRUE(encode(g, n).ok());
  EXPECT_EQ(kHeaderSize + n + kTagSize, 64U);
}

TEST(Messages, PayloadSizes) {
  std::size_t n = 0;
  EXPECT_TRUE(encode(Hello{}, n).ok());
  EXPECT_EQ(n, 24U);
  Welcome w;
  w.session_id = 1;
  EXPECT_TRUE(encode(w, n).ok());
  EXPECT_EQ(n, 44U);
  EXPECT_TRUE(encode(Heartbeat{}, n).ok());
  EXPECT_EQ(n, 22U);
  Command c;
  c.code = CommandCode::kMoveJoint;
  c.arg_count = 6;
  EXPECT_TRUE(encode(c, n).ok());
  EXPECT_EQ(n, 8U + 24U);
  State s;
  s.n_joints = 8;
  EXPECT_TRUE(encode(s, n).ok());
  EXPECT_EQ(n, 72U + 64U);
  EXPECT_LE(kHeaderSize + n + kTagSize, kMaxFrame);
}

TEST(Messages, GoalRefusesNonFinitePositionAndSpeed) {
  std::size_t n = 0;
  Goal g;
  g.position_mm[1] = kNaN;
  auto r = encode(g, n);
  EXPECT_EQ(r.reason, Reason::kNotFinite);
  EXPECT_EQ(r.field, 4);
  g.position_mm[1] = kInf;
  EXPECT_EQ(encode(g, n).reason, Reason::kNotFinite);
  g.position_mm[1] = 0.F;
  g.speed_limit_mm_s = kNaN;
  r = encode(g, n);
  EXPECT_EQ(r.reason, Reason::kNotFinite);
  EXPECT_EQ(r.field, 6);
}

TEST(Messages, GoalRefusesOutOfRange) {
  std::size_t n = 0;
  Goal g;
  g.position_mm[0] = 2.0e5F;
  EXPECT_EQ(encode(g, n).reason, Reason::kOutOfRange);
  g.position_mm[0] = 0.F;
  g.speed_limit_mm_s = -1.F;
  EXPECT_EQ(encode(g, n).reason, Reason::kOutOfRange);
  g.speed_limit_mm_s = 7000.F;
  EXPECT_EQ(encode(g, n).reason, Reason::kOutOfRange);
  g.speed_limit_mm_s = 0.F;
  g.has_orientation = true;
  g.orientation_wxyz = {2.F, 0.F, 0.F, 0.F};
  auto r = encode(g, n);
  EXPECT_EQ(r.reason, Reason::kOutOfRange);
  EXPECT_EQ(r.field, 5);
  g.frame = static_cast<FrameId>(9);
  EXPECT_EQ(encode(g, n).reason, Reason::kUnknownFrame);
}

TEST(Messages, GoalDecodeRefusesReservedBitsAndStrayOrientation) {
  Goal g;
  std::array<std::uint8_t, kMaxPayload> buf{};
  std::size_t n = 0;
  ASSERT_TRUE(encode_payload(g, buf, n).ok());
  Message m;
  auto p = std::span<const std::uint8_t>(buf.data(), n);
  ASSERT_TRUE(decode_payload(0x10, p, m).ok());
  buf[13] |= 0x80;  // reserved flag bit
  EXPECT_EQ(decode_payload(0x10, p, m).reason, Reason::kReservedBits);
  buf[13] &= 0x7F;
  buf[26] = 1;  // orientation bytes without the has-orientation flag
  EXPECT_EQ(decode_payload(0x10, p, m).reason, Reason::kReservedBits);
}

TEST(Messages, CommandArgumentRules) {
  std::size_t n = 0;
  Command c;
  c.code = CommandCode::kStartup;
  c.arg_count = 1;
  EXPECT_EQ(encode(c, n).reason, Reason::kBadArguments);
  c.code = CommandCode::kMoveCartesian;
  c.arg_count = 5;
  EXPECT_EQ(encode(c, n).reason, Reason::kBadArguments);
  c.arg_count = 7;
  c.args = {1.F, 2.F, 3.F, 0.F, 0.F, 0.F, 0.F};  // zero quaternion
  EXPECT_EQ(encode(c, n).reason, Reason::kOutOfRange);
  c.args = {1.F, 2.F, 3.F, 1.F, 0.F, 0.F, 0.F};
  EXPECT_TRUE(encode(c, n).ok());
  c.args[1] = kNaN;
  EXPECT_EQ(encode(c, n).reason, Reason::kNotFinite);
  c.code = static_cast<CommandCode>(200);
  EXPECT_EQ(encode(c, n).reason, Reason::kUnknownCommand);
  c.code = CommandCode::kSetPort;
  c.arg_count = 4;
  c.args = {0.F, 0.F, 0.F, -5.F};  // instrument length must be positive
  EXPECT_EQ(encode(c, n).reason, Reason::kOutOfRange);
}

TEST(Messages, CommandDecodeChecksLengthAgainstArgCount) {
  Command c;
  c.code = CommandCode::kMoveJoint;
  c.arg_count = 2;
  std::array<std::uint8_t, kMaxPayload> buf{};
  std::size_t n = 0;
  ASSERT_TRUE(encode_payload(c, buf, n).ok());
  Message m;
  EXPECT_TRUE(decode_payload(0x11, std::span(buf.data(), n), m).ok());
  EXPECT_EQ(decode_payload(0x11, std::span(buf.data(), n - 4), m).reason, Reason::kBadLength);
  EXPECT_EQ(decode_payload(0x11, std::span(buf.data(), n + 4), m).reason, Reason::kBadLength);
}

TEST(Messages, FixedSizeTypesRefuseOtherSizes) {
  std::array<std::uint8_t, kMaxPayload> buf{};
  Message m;
  for (std::uint8_t t : {0x01, 0x02, 0x03, 0x10, 0x12, 0x13, 0x21}) {
    EXPECT_EQ(decode_payload(t, std::span(buf.data(), 3), m).reason, Reason::kBadLength) << int(t);
  }
  EXPECT_EQ(decode_payload(0x20, std::span(buf.data(), 71), m).reason, Reason::kBadLength);
}

TEST(Messages, StateValidation) {
  std::size_t n = 0;
  State s;
  s.n_joints = 9;
  EXPECT_EQ(encode(s, n).reason, Reason::kOutOfRange);
  s.n_joints = 3;
  s.joint_velocity[2] = kInf;
  EXPECT_EQ(encode(s, n).reason, Reason::kNotFinite);
  s.joint_velocity[2] = 0.F;
  s.joint_velocity[5] = kNaN;  // beyond n_joints: not sent, not checked
  EXPECT_TRUE(encode(s, n).ok());
  s.flags = 0x80;
  EXPECT_EQ(encode(s, n).reason, Reason::kReservedBits);
  s.flags = 0;
  s.mode = static_cast<Mode>(42);
  EXPECT_EQ(encode(s, n).reason, Reason::kOutOfRange);
}

TEST(Messages, FaultAndWelcomeValidation) {
  std::size_t n = 0;
  FaultEvent f;
  f.value = kNaN;
  EXPECT_EQ(encode(f, n).reason, Reason::kNotFinite);
  f.value = 1.F;
  f.code = static_cast<FaultCode>(kFaultCodeCount);
  EXPECT_EQ(encode(f, n).reason, Reason::kOutOfRange);
  Welcome w;  // session id 0 is reserved for the handshake
  EXPECT_EQ(encode(w, n).reason, Reason::kOutOfRange);
  Hello h;
  h.version_min = 3;
  h.version_max = 2;
  EXPECT_EQ(encode(h, n).reason, Reason::kOutOfRange);
}

TEST(Messages, NegativeTimestampsRefused) {
  std::size_t n = 0;
  Heartbeat h;
  h.echo_time_ns = -1;
  auto r = encode(h, n);
  EXPECT_EQ(r.reason, Reason::kOutOfRange);
  EXPECT_EQ(r.field, 1);
  Goal g;
  g.sample_time_ns = -5;
  EXPECT_EQ(encode(g, n).reason, Reason::kOutOfRange);
  State s;
  s.time_ns = std::numeric_limits<std::int64_t>::min();
  EXPECT_EQ(encode(s, n).reason, Reason::kOutOfRange);
  FaultEvent f;
  f.time_ns = -1;
  EXPECT_EQ(encode(f, n).reason, Reason::kOutOfRange);
}

TEST(Messages, UnknownTypeIsNotKnown) {
  EXPECT_FALSE(is_known_type(0x00));
  EXPECT_FALSE(is_known_type(0x7F));
  EXPECT_TRUE(is_known_type(0x10));
  Message m;
  std::array<std::uint8_t, 4> buf{};
  EXPECT_FALSE(decode_payload(0x7F, buf, m).ok());
}

}  // namespace
}  // namespace sonoservo::protocol
