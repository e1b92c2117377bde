// One test per malformation class: each checks the specific counter and reason, and that
// nothing reached the application.
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <vector>

#include "sonoservo/protocol/endpoint.hpp"
#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

using Buf = std::array<std::uint8_t, kMaxFrame>;

class Malformed : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(pair.handshake(0)); }

  std::vector<std::uint8_t> goal_frame(std::uint32_t id = 1) {
    Goal g;
    g.goal_id = id;
    g.position_mm = {10.F, 20.F, 30.F};
    Buf out{};
    const auto s = pair.host.send(g, 0, out);
    EXPECT_TRUE(s.ok());
    return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(s.len)};
  }
  RxResult deliver(const std::vector<std::uint8_t>& f) { return pair.ctl.receive(f, 1000, reply); }

  test::LinkPair pair{test::test_key(), 11};
  Buf reply{};
};

TEST_F(Malformed, Short) {
  auto f = goal_frame();
  f.resize(kMinFrame - 1);
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kShort);
  EXPECT_EQ(pair.ctl.counters().rx_short, 1U);
  EXPECT_FALSE(r.has_message);
}

TEST_F(Malformed, Long) {
  auto f = goal_frame();
  f.push_back(0);
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kLong);
  EXPECT_EQ(pair.ctl.counters().rx_long, 1U);
}

TEST_F(Malformed, BadMagic) {
  auto f = goal_frame();
  f[1] = 'X';
  EXPECT_EQ(deliver(f).error, RxError::kBadMagic);
  EXPECT_EQ(pair.ctl.counters().rx_bad_magic, 1U);
}

TEST_F(Malformed, BadVersionAnsweredWithVersionsSpoken) {
  auto f = goal_frame();
  f[2] = 7;
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kBadVersion);
  EXPECT_EQ(pair.ctl.counters().rx_bad_version, 1U);
  ASSERT_GT(r.reply_len, 0U);
  Buf scratch{};
  const auto h = pair.host.receive(std::span(reply.data(), r.reply_len), 1000, scratch);
  ASSERT_TRUE(h.ok());
  const auto& nack = std::get<Nack>(h.message);
  EXPECT_EQ(nack.reason, Reason::kUnsupportedVersion);
  EXPECT_EQ(nack.version_min, kVersionMin);
  EXPECT_EQ(nack.version_max, kVersionMax);
  EXPECT_EQ(pair.host.peer_version_max(), kVersionMax);
}

TEST_F(Malformed, BadLengthFieldTooLarge) {
  auto f = goal_frame();
  f[4] = 0xFF;
  f[5] = 0x01;  // 511 > kMaxPayload
  EXPECT_EQ(deliver(f).error, RxError::kBadLength);
  EXPECT_EQ(pair.ctl.counters().rx_bad_length, 1U);
}

TEST_F(Malformed, BadLengthTruncatedFrame) {
  auto f = goal_frame();
  f.resize(f.size() - 3);  // length field now claims more than is present
  EXPECT_EQ(deliver(f).error, RxError::kBadLength);
  EXPECT_EQ(pair.ctl.counters().rx_bad_length, 1U);
}

TEST_F(Malformed, BadMac) {
  auto f = goal_frame();
  f[20] ^= 0x01;  // payload byte
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kBadMac);
  EXPECT_EQ(pair.ctl.counters().rx_bad_mac, 1U);
  EXPECT_EQ(r.reply_len, 0U);  // no answer to forgeries
}

TEST_F(Malformed, Replay) {
  const auto f = goal_frame();
  EXPECT_TRUE(deliver(f).ok());
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kReplay);
  EXPECT_EQ(pair.ctl.counters().rx_replay, 1U);
}

TEST_F(Malformed, ReorderInsideWindowAcceptedAndCounted) {
  const auto a = goal_frame(1);
  const auto b = goal_frame(2);
  EXPECT_TRUE(deliver(b).ok());
  const auto r = deliver(a);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.reordered);
  EXPECT_EQ(pair.ctl.counters().rx_reordered, 1U);
}

TEST_F(Malformed, ReorderBeyondWindowRefused) {
  const auto old = goal_frame(1);
  std::vector<std::uint8_t> last;
  for (std::uint32_t i = 0; i < ReplayWindow::kSize + 1; ++i) last = goal_frame(2 + i);
  EXPECT_TRUE(deliver(last).ok());
  EXPECT_EQ(deliver(old).error, RxError::kTooOld);
  EXPECT_EQ(pair.ctl.counters().rx_too_old, 1U);
}

TEST_F(Malformed, NaNFieldRefusedWithReasonAndNack) {
  Goal g;
  g.goal_id = 5;
  std::array<std::uint8_t, kMaxPayload> p{};
  std::size_t n = 0;
  ASSERT_TRUE(encode_payload(g, p, n).ok());
  const std::uint32_t nan = 0x7FC00000;
  for (int i = 0; i < 4; ++i)
    p[18 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(nan >> (8 * i));  // y
  Buf out{};
  const auto s =
      pair.host.send_raw(static_cast<std::uint8_t>(MsgType::kGoal), std::span(p.data(), n), out);
  const auto r = pair.ctl.receive(std::span(out.data(), s.len), 1000, reply);
  EXPECT_EQ(r.error, RxError::kBadField);
  EXPECT_EQ(r.codec.reason, Reason::kNotFinite);
  EXPECT_FALSE(r.has_message);
  EXPECT_EQ(pair.ctl.counters().rx_bad_field, 1U);
  ASSERT_GT(r.reply_len, 0U);
  Buf scratch{};
  const auto h = pair.host.receive(std::span(reply.data(), r.reply_len), 1000, scratch);
  ASSERT_TRUE(h.ok());
  const auto& nack = std::get<Nack>(h.message);
  EXPECT_EQ(nack.reason, Reason::kNotFinite);
  EXPECT_EQ(nack.request_id, 5U);
  EXPECT_EQ(nack.ref_seq, read_header(std::span(out.data(), s.len)).seq);
  EXPECT_EQ(nack.ref_type, static_cast<std::uint8_t>(MsgType::kGoal));
}

TEST_F(Malformed, UnknownTypeCountedAndSkipped) {
  const std::array<std::uint8_t, 4> p{1, 2, 3, 4};
  Buf out{};
  const auto s = pair.host.send_raw(0x7E, p, out);
  const auto r = pair.ctl.receive(std::span(out.data(), s.len), 1000, reply);
  EXPECT_EQ(r.error, RxError::kUnknownType);
  EXPECT_EQ(r.reply_len, 0U);
  EXPECT_EQ(pair.ctl.counters().rx_unknown_type, 1U);
  // The session goes on.
  EXPECT_TRUE(deliver(goal_frame(9)).ok());
}

TEST_F(Malformed, WrongDirection) {
  // A controller-only type sealed by the host is authentic but never accepted by a controller.
  const std::array<std::uint8_t, 12> p{};
  Buf out{};
  const auto s = pair.host.send_raw(static_cast<std::uint8_t>(MsgType::kAck), p, out);
  EXPECT_EQ(pair.ctl.receive(std::span(out.data(), s.len), 1000, reply).error,
            RxError::kWrongDirection);
  EXPECT_EQ(pair.ctl.counters().rx_wrong_direction, 1U);
}

TEST_F(Malformed, UnknownSessionAnswered) {
  auto f = goal_frame();
  f[6] ^= 0x5A;  // other session id
  const auto r = deliver(f);
  EXPECT_EQ(r.error, RxError::kNoSession);
  EXPECT_EQ(pair.ctl.counters().rx_no_session, 1U);
}

}  // namespace
}  // namespace sonoservo::protocol
