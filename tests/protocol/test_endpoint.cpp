// Session behaviour of the endpoint: handshake, delivery, heartbeats, watchdog timing on a
// simulated clock, restarts of either side, and what a replay of handshake frames can do.
#include "sonoservo/protocol/endpoint.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

using Buf = std::array<std::uint8_t, kMaxFrame>;
constexpr std::int64_t kMs = 1'000'000;

std::vector<std::uint8_t> bytes(const Buf& b, std::size_t n) {
  return {b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(Endpoint, HandshakeOpensOneSessionOnBothSides) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  EXPECT_EQ(p.host.session_id(), p.ctl.session_id());
  EXPECT_NE(p.host.session_id(), 0U);
  EXPECT_EQ(p.ctl.counters().sessions_opened, 1U);
  EXPECT_EQ(p.host.counters().sessions_opened, 1U);
}

TEST(Endpoint, NoApplicationSendBeforeSession) {
  test::LinkPair p(test::test_key());
  Buf out{};
  EXPECT_EQ(p.host.send(Goal{}, 0, out).error, SendError::kNoSession);
  EXPECT_EQ(p.ctl.send(State{}, 0, out).error, SendError::kNoSession);
}

TEST(Endpoint, RolesOnlySendTheirTypes) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  Buf out{};
  EXPECT_EQ(p.host.send(State{}, 0, out).error, SendError::kWrongDirection);
  EXPECT_EQ(p.ctl.send(Goal{}, 0, out).error, SendError::kWrongDirection);
  EXPECT_EQ(p.host.send(Hello{}, 0, out).error, SendError::kWrongDirection);
}

TEST(Endpoint, GoalDeliveredOnce) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  Goal g;
  g.goal_id = 42;
  g.position_mm = {1.F, 2.F, 3.F};
  Buf out{}, reply{};
  const auto s = p.host.send(g, kMs, out);
  ASSERT_TRUE(s.ok());
  auto r = p.ctl.receive(std::span(out.data(), s.len), kMs, reply);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r.has_message);
  const auto& got = std::get<Goal>(r.message);
  EXPECT_EQ(got.goal_id, 42U);
  EXPECT_EQ(got.position_mm[2], 3.F);
  r = p.ctl.receive(std::span(out.data(), s.len), kMs, reply);
  EXPECT_EQ(r.error, RxError::kReplay);
  EXPECT_FALSE(r.has_message);
}

TEST(Endpoint, SenderRefusesInvalidMessage) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  Goal g;
  g.position_mm[0] = std::numeric_limits<float>::quiet_NaN();
  Buf out{};
  const auto s = p.host.send(g, 0, out);
  EXPECT_EQ(s.error, SendError::kInvalid);
  EXPECT_EQ(s.codec.reason, Reason::kNotFinite);
}

TEST(Endpoint, HeartbeatsMeasureRoundTripOnSimulatedClock) {
  EndpointConfig cfg;
  cfg.heartbeat_period_ns = 50 * kMs;
  test::LinkPair p(test::test_key(), 3, cfg);
  ASSERT_TRUE(p.handshake(0));
  Buf out{}, reply{};
  // Controller heartbeat at t=10 ms arrives at t=12 ms; host answers at t=20 ms, arrives 22 ms.
  std::size_t n = p.ctl.poll(10 * kMs, out);
  ASSERT_GT(n, 0U);
  ASSERT_TRUE(p.host.receive(std::span(out.data(), n), 12 * kMs, reply).ok());
  n = p.host.poll(60 * kMs, out);  // host's period elapsed since its first heartbeat at t=0
  ASSERT_GT(n, 0U);
  ASSERT_TRUE(p.ctl.receive(std::span(out.data(), n), 62 * kMs, reply).ok());
  // rtt = 62 − 10 − (60 − 12) = 4 ms
  EXPECT_EQ(p.ctl.rtt_ns(), 4 * kMs);
  // Not due again before the period.
  EXPECT_EQ(p.ctl.poll(30 * kMs, out), 0U);
  EXPECT_GT(p.ctl.poll(61 * kMs, out), 0U);
}

TEST(Endpoint, LinkUpFollowsLastAuthenticFrame) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(5 * kMs));
  EXPECT_TRUE(p.ctl.link_up(100 * kMs, 100 * kMs));
  EXPECT_FALSE(p.ctl.link_up(106 * kMs, 100 * kMs));
  // A forged frame does not refresh the link.
  Buf junk{};
  junk[0] = kMagic[0];
  junk[1] = kMagic[1];
  junk[2] = 1;
  junk[3] = 0x03;
  junk[4] = 22;
  junk[6] = static_cast<std::uint8_t>(p.ctl.session_id());
  junk[7] = static_cast<std::uint8_t>(p.ctl.session_id() >> 8);
  junk[8] = static_cast<std::uint8_t>(p.ctl.session_id() >> 16);
  junk[9] = static_cast<std::uint8_t>(p.ctl.session_id() >> 24);
  junk[10] = 99;
  Buf reply{};
  auto r = p.ctl.receive(std::span(junk.data(), kHeaderSize + 22 + kTagSize), 104 * kMs, reply);
  EXPECT_EQ(r.error, RxError::kBadMac);
  EXPECT_FALSE(p.ctl.link_up(106 * kMs, 100 * kMs));
}

TEST(Endpoint, HostRetriesHelloUntilAnswered) {
  EndpointConfig cfg;
  cfg.hello_retry_ns = 100 * kMs;
  test::LinkPair p(test::test_key(), 4, cfg);
  Buf out{};
  EXPECT_GT(p.host.poll(0, out), 0U);
  EXPECT_EQ(p.host.poll(50 * kMs, out), 0U);
  const std::size_t n = p.host.poll(100 * kMs, out);
  ASSERT_GT(n, 0U);
  EXPECT_EQ(out[3], static_cast<std::uint8_t>(MsgType::kHello));
}

TEST(Endpoint, RetransmittedHelloGetsTheSameWelcome) {
  test::LinkPair p(test::test_key());
  Buf hello{}, w1{}, w2{};
  const std::size_t n = p.host.poll(0, hello);
  const auto r1 = p.ctl.receive(std::span(hello.data(), n), 0, w1);
  const auto r2 = p.ctl.receive(std::span(hello.data(), n), kMs, w2);
  ASSERT_GT(r1.reply_len, 0U);
  ASSERT_EQ(r1.reply_len, r2.reply_len);
  // Same session id and nonces; only the handshake sequence number differs.
  EXPECT_TRUE(std::equal(w1.begin() + kHeaderSize,
                         w1.begin() + static_cast<std::ptrdiff_t>(r1.reply_len) - 16,
                         w2.begin() + kHeaderSize));
}

TEST(Endpoint, ReplayedWelcomeIsStale) {
  test::LinkPair p(test::test_key());
  Buf hello{}, welcome{}, scratch{};
  const std::size_t n = p.host.poll(0, hello);
  const auto r1 = p.ctl.receive(std::span(hello.data(), n), 0, welcome);
  ASSERT_TRUE(p.host.receive(std::span(welcome.data(), r1.reply_len), 0, scratch).ok());
  const auto again = p.host.receive(std::span(welcome.data(), r1.reply_len), kMs, scratch);
  EXPECT_EQ(again.error, RxError::kStaleHandshake);
  EXPECT_EQ(p.host.counters().rx_stale_handshake, 1U);
}

TEST(Endpoint, ReplayedHelloDoesNotDisturbTheOpenSession) {
  test::LinkPair p(test::test_key());
  Buf hello{}, welcome{}, scratch{}, out{};
  const std::size_t n = p.host.poll(0, hello);
  const auto hello_bytes = bytes(hello, n);
  const auto r1 = p.ctl.receive(hello_bytes, 0, welcome);
  ASSERT_TRUE(p.host.receive(std::span(welcome.data(), r1.reply_len), 0, scratch).ok());
  std::size_t hb = p.host.poll(0, out);
  ASSERT_TRUE(p.ctl.receive(std::span(out.data(), hb), 0, scratch).session_opened);
  const std::uint32_t sid = p.ctl.session_id();
  // An attacker replays the old HELLO: the controller offers a new session, but keeps the
  // current one until a key holder uses the new one.
  const auto rr = p.ctl.receive(hello_bytes, 10 * kMs, scratch);
  EXPECT_TRUE(rr.ok());
  EXPECT_EQ(p.ctl.session_id(), sid);
  Goal g;
  g.goal_id = 1;
  const auto s = p.host.send(g, 11 * kMs, out);
  const auto rg = p.ctl.receive(std::span(out.data(), s.len), 11 * kMs, scratch);
  EXPECT_TRUE(rg.ok());
  EXPECT_FALSE(rg.session_opened);
  EXPECT_EQ(p.ctl.session_id(), sid);
}

TEST(Endpoint, ControllerRestartIsDetectedAndSessionReopened) {
  EndpointConfig cfg;
  cfg.unauth_reply_interval_ns = 0;
  test::LinkPair p(test::test_key(), 5, cfg);
  ASSERT_TRUE(p.handshake(0));
  const std::uint32_t old_sid = p.host.session_id();
  // The controller process restarts: a fresh endpoint with the same key.
  test::DeterministicBytes rng2(77);
  Endpoint ctl2(Role::kController, test::test_key(), cfg, rng2.source());
  Buf out{}, reply{}, scratch{};
  Goal g;
  g.goal_id = 3;
  auto s = p.host.send(g, 10 * kMs, out);
  auto r = ctl2.receive(std::span(out.data(), s.len), 10 * kMs, reply);
  EXPECT_EQ(r.error, RxError::kNoSession);
  EXPECT_FALSE(r.has_message);  // nothing moves on a frame from an unknown session
  ASSERT_GT(r.reply_len, 0U);
  ASSERT_TRUE(p.host.receive(std::span(reply.data(), r.reply_len), 10 * kMs, scratch).ok());
  // The host re-opens at once.
  std::size_t n = p.host.poll(10 * kMs, out);
  ASSERT_EQ(out[3], static_cast<std::uint8_t>(MsgType::kHello));
  r = ctl2.receive(std::span(out.data(), n), 11 * kMs, reply);
  ASSERT_TRUE(p.host.receive(std::span(reply.data(), r.reply_len), 11 * kMs, scratch).ok());
  n = p.host.poll(11 * kMs, out);
  r = ctl2.receive(std::span(out.data(), n), 11 * kMs, reply);
  EXPECT_TRUE(r.session_opened);
  EXPECT_NE(p.host.session_id(), old_sid);
  EXPECT_EQ(p.host.session_id(), ctl2.session_id());
}

TEST(Endpoint, HostRestartOpensNewSessionAndOldOneDies) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  Buf old_goal{}, out{}, reply{}, scratch{};
  const auto old = p.host.send(Goal{}, kMs, old_goal);
  test::DeterministicBytes rng2(99);
  Endpoint host2(Role::kHost, test::test_key(), {}, rng2.source());
  std::size_t n = host2.poll(2 * kMs, out);
  auto r = p.ctl.receive(std::span(out.data(), n), 2 * kMs, reply);
  ASSERT_TRUE(host2.receive(std::span(reply.data(), r.reply_len), 2 * kMs, scratch).ok());
  n = host2.poll(2 * kMs, out);
  r = p.ctl.receive(std::span(out.data(), n), 2 * kMs, reply);
  EXPECT_TRUE(r.session_opened);
  EXPECT_EQ(p.ctl.session_id(), host2.session_id());
  // A frame of the old session (sent before the restart) is now refused.
  r = p.ctl.receive(std::span(old_goal.data(), old.len), 3 * kMs, reply);
  EXPECT_EQ(r.error, RxError::kNoSession);
}

TEST(Endpoint, HostReconnectsAfterSilence) {
  EndpointConfig cfg;
  cfg.link_timeout_ns = 200 * kMs;
  test::LinkPair p(test::test_key(), 6, cfg);
  ASSERT_TRUE(p.handshake(0));
  Buf out{};
  std::size_t n = p.host.poll(150 * kMs, out);
  ASSERT_GT(n, 0U);
  EXPECT_EQ(out[3], static_cast<std::uint8_t>(MsgType::kHeartbeat));
  n = p.host.poll(201 * kMs, out);
  ASSERT_GT(n, 0U);
  EXPECT_EQ(out[3], static_cast<std::uint8_t>(MsgType::kHello));
  EXPECT_TRUE(p.host.established());  // keeps the old session until a new one is open
}

TEST(Endpoint, ReflectedFrameFailsAuthentication) {
  test::LinkPair p(test::test_key());
  ASSERT_TRUE(p.handshake(0));
  Buf out{}, reply{};
  const auto s = p.host.send(Goal{}, 0, out);
  const auto r = p.host.receive(std::span(out.data(), s.len), 0, reply);
  EXPECT_EQ(r.error, RxError::kBadMac);
}

TEST(Endpoint, WrongKeyCannotOpenSession) {
  Key other = test::test_key();
  other[0] ^= 0xFF;
  test::DeterministicBytes a(1), b(2);
  Endpoint host(Role::kHost, other, {}, a.source());
  Endpoint ctl(Role::kController, test::test_key(), {}, b.source());
  Buf out{}, reply{};
  const std::size_t n = host.poll(0, out);
  const auto r = ctl.receive(std::span(out.data(), n), 0, reply);
  EXPECT_EQ(r.error, RxError::kBadMac);
  EXPECT_EQ(r.reply_len, 0U);
  EXPECT_FALSE(ctl.established());
}

TEST(Endpoint, HelloWithoutCommonVersionGetsVersionNack) {
  test::DeterministicBytes a(1), b(2);
  Endpoint host(Role::kHost, test::test_key(), {}, a.source());
  Endpoint ctl(Role::kController, test::test_key(), {}, b.source());
  Buf out{}, reply{}, scratch{};
  // A future host that speaks only versions 2..3, framed in v1 as every peer must accept.
  Hello h;
  h.version_min = 2;
  h.version_max = 3;
  Buf payload{};
  std::size_t n = 0;
  ASSERT_TRUE(encode_payload(h, std::span(payload.data(), kMaxPayload), n).ok());
  std::copy(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n),
            out.begin() + kHeaderSize);
  Header hd;
  hd.type = static_cast<std::uint8_t>(MsgType::kHello);
  hd.payload_len = static_cast<std::uint16_t>(n);
  hd.seq = 1;
  const std::size_t len = seal_in_place(
      hd, MacKey(derive_handshake_key(test::test_key(), Direction::kHostToController)), out);
  const auto r = ctl.receive(std::span(out.data(), len), 0, reply);
  ASSERT_TRUE(r.ok());
  ASSERT_GT(r.reply_len, 0U);
  EXPECT_EQ(reply[3], static_cast<std::uint8_t>(MsgType::kNack));
  // Our (v1) host decodes it and learns what the controller speaks.
  const auto hr = host.receive(std::span(reply.data(), r.reply_len), 0, scratch);
  ASSERT_TRUE(hr.ok());
  EXPECT_EQ(std::get<Nack>(hr.message).reason, Reason::kUnsupportedVersion);
  EXPECT_EQ(host.peer_version_max(), kVersionMax);
  EXPECT_FALSE(ctl.established());
}

TEST(Endpoint, UnauthenticatedRepliesAreRateLimited) {
  EndpointConfig cfg;
  cfg.unauth_reply_interval_ns = 100 * kMs;
  test::DeterministicBytes b(2);
  Endpoint ctl(Role::kController, test::test_key(), cfg, b.source());
  Buf frame{}, reply{};
  frame[0] = kMagic[0];
  frame[1] = kMagic[1];
  frame[2] = 9;  // unknown version
  int replies = 0;
  for (int i = 0; i < 1000; ++i) {  // 1000 frames within 100 ms
    const auto r = ctl.receive(std::span(frame.data(), kMinFrame), i * 100'000, reply);
    EXPECT_EQ(r.error, RxError::kBadVersion);
    if (r.reply_len > 0) ++replies;
  }
  EXPECT_EQ(replies, 1);
  EXPECT_EQ(ctl.counters().replies_suppressed, 999U);
}

}  // namespace
}  // namespace sonoservo::protocol
