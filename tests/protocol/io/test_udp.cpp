// Real UDP sockets on loopback (IPv4 and IPv6): a host and a controller endpoint talk through
// the kernel, with a stranger injecting forged and garbage datagrams.
#include "sonoservo/protocol_io/udp.hpp"

#include <gtest/gtest.h>

#include <array>

#include "sonoservo/protocol/endpoint.hpp"
#include "test_random.hpp"

namespace sonoservo::protocol_io {
namespace {

using protocol::kMaxFrame;

UdpSocket bound(const char* host) {
  Address a;
  std::string err;
  EXPECT_TRUE(resolve(host, 0, a, err)) << err;
  UdpSocket s;
  EXPECT_TRUE(s.open(a, err)) << err;
  return s;
}

Address addr_of(const char* host, const UdpSocket& s) {
  Address a;
  std::string err;
  EXPECT_TRUE(resolve(host, s.local_port(), a, err)) << err;
  return a;
}

// Receives one datagram, waiting at most 1 s.
bool recv_one(UdpSocket& s, std::array<std::uint8_t, kMaxFrame + 1>& buf, std::size_t& n,
              Address& from) {
  for (int i = 0; i < 100; ++i) {
    if (s.receive(buf, n, from) == IoStatus::kOk) return true;
    s.wait_readable(10);
  }
  return false;
}

void session_over(const char* host) {
  UdpSocket hs = bound(host), cs = bound(host);
  const Address to_ctl = addr_of(host, cs);
  test::LinkPair p(test::test_key(), 31);
  std::array<std::uint8_t, kMaxFrame> out{}, reply{};
  std::array<std::uint8_t, kMaxFrame + 1> in{};
  std::size_t n = 0;
  Address from;

  ASSERT_EQ(hs.send(std::span(out.data(), p.host.poll(0, out)), to_ctl), IoStatus::kOk);
  ASSERT_TRUE(recv_one(cs, in, n, from));
  auto r = p.ctl.receive(std::span(in.data(), n), 0, reply);
  ASSERT_GT(r.reply_len, 0U);
  ASSERT_EQ(cs.send(std::span(reply.data(), r.reply_len), from), IoStatus::kOk);
  ASSERT_TRUE(recv_one(hs, in, n, from));
  ASSERT_TRUE(p.host.receive(std::span(in.data(), n), 0, reply).ok());
  ASSERT_TRUE(p.host.established());

  protocol::Goal g;
  g.goal_id = 77;
  const auto s = p.host.send(g, 0, out);
  ASSERT_EQ(hs.send(std::span(out.data(), s.len), to_ctl), IoStatus::kOk);
  ASSERT_TRUE(recv_one(cs, in, n, from));
  r = p.ctl.receive(std::span(in.data(), n), 0, reply);
  ASSERT_TRUE(r.ok()) << static_cast<int>(r.error);
  EXPECT_TRUE(r.session_opened);
  EXPECT_EQ(std::get<protocol::Goal>(r.message).goal_id, 77U);

  // A stranger without the key: forged frame and an oversized datagram.
  UdpSocket stranger = bound(host);
  std::array<std::uint8_t, 400> junk{};
  junk[0] = protocol::kMagic[0];
  junk[1] = protocol::kMagic[1];
  junk[2] = 1;
  ASSERT_EQ(stranger.send(std::span(out.data(), s.len - 1), to_ctl), IoStatus::kOk);
  ASSERT_EQ(stranger.send(junk, to_ctl), IoStatus::kOk);
  ASSERT_TRUE(recv_one(cs, in, n, from));
  EXPECT_EQ(p.ctl.receive(std::span(in.data(), n), 0, reply).error, protocol::RxError::kBadLength);
  ASSERT_TRUE(recv_one(cs, in, n, from));
  EXPECT_EQ(n, kMaxFrame + 1);  // truncated by the socket, reported as too long
  EXPECT_EQ(p.ctl.receive(std::span(in.data(), n), 0, reply).error, protocol::RxError::kLong);
}

TEST(Udp, SessionOverIpv4Loopback) {
  session_over("127.0.0.1");
}

TEST(Udp, SessionOverIpv6Loopback) {
  Address a;
  std::string err;
  UdpSocket probe;
  if (!resolve("::1", 0, a, err) || !probe.open(a, err))
    GTEST_SKIP() << "no IPv6 loopback: " << err;
  session_over("::1");
}

TEST(Udp, ParseEndpointForms) {
  Address a;
  std::string err;
  ASSERT_TRUE(parse_endpoint("127.0.0.1:1234", 1, a, err)) << err;
  EXPECT_EQ(a.to_string(), "127.0.0.1:1234");
  ASSERT_TRUE(parse_endpoint("127.0.0.2", 47800, a, err)) << err;
  EXPECT_EQ(a.to_string(), "127.0.0.2:47800");
  if (parse_endpoint("[::1]:99", 1, a, err)) {
    EXPECT_EQ(a.to_string(), "[::1]:99");
  }
  EXPECT_FALSE(parse_endpoint("127.0.0.1:70000", 1, a, err));
  EXPECT_FALSE(parse_endpoint("[::1", 1, a, err));
  EXPECT_FALSE(parse_endpoint("127.0.0.1:abc", 1, a, err));
}

}  // namespace
}  // namespace sonoservo::protocol_io
