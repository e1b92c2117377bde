// Frames over real byte streams (TCP on loopback, a pty pair as a serial line) with garbage
// written between them.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <vector>

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol/stream.hpp"
#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

// Writes 20 GOAL frames with garbage before each into `tx`, reads `rx` in odd-sized chunks
// through the deframer, and checks every goal arrived in order.
void frames_survive_garbage(int tx, int rx, bool close_tx_when_done) {
  test::LinkPair p(test::test_key(), 41);
  ASSERT_TRUE(p.handshake(0));
  std::vector<std::uint8_t> wire;
  const std::array<std::uint8_t, 7> garbage{0x53, 0x00, 0xFF, 0x53, 0x56, 0x09, 0x11};
  for (std::uint32_t i = 1; i <= 20; ++i) {
    Goal g;
    g.goal_id = i;
    std::array<std::uint8_t, kMaxFrame> out{};
    const auto s = p.host.send(g, 0, out);
    wire.insert(wire.end(), garbage.begin(), garbage.end());
    wire.insert(wire.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(s.len));
  }
  ASSERT_EQ(::write(tx, wire.data(), wire.size()), static_cast<ssize_t>(wire.size()));
  if (close_tx_when_done) ::close(tx);

  StreamDeframer d;
  std::vector<std::uint32_t> ids;
  std::array<std::uint8_t, 97> chunk{};  // odd size: frames arrive split
  std::array<std::uint8_t, kMaxFrame> reply{};
  std::size_t got = 0;
  for (int iter = 0; iter < 1000 && got < wire.size(); ++iter) {
    pollfd pf{rx, POLLIN, 0};
    if (::poll(&pf, 1, 1000) <= 0) break;
    const ssize_t n = ::read(rx, chunk.data(), chunk.size());
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
    d.feed(std::span(chunk.data(), static_cast<std::size_t>(n)));
    for (auto f = d.next(); !f.empty(); f = d.next()) {
      const auto r = p.ctl.receive(f, 0, reply);
      if (r.ok()) ids.push_back(std::get<Goal>(r.message).goal_id);
      d.consume(authenticated(r.error));
    }
  }
  ASSERT_EQ(ids.size(), 20U);
  for (std::uint32_t i = 0; i < 20; ++i) EXPECT_EQ(ids[i], i + 1);
  EXPECT_EQ(d.counters().garbage_bytes, 20U * garbage.size());
}

TEST(StreamSerial, FramesSurviveGarbageOnAPtyPair) {
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  termios t{};
  ASSERT_EQ(::tcgetattr(slave, &t), 0);
  ::cfmakeraw(&t);  // a serial line carries bytes, not text
  ASSERT_EQ(::tcsetattr(slave, TCSANOW, &t), 0);
  frames_survive_garbage(master, slave, false);
  ::close(master);
  ::close(slave);
}

TEST(StreamTcp, FramesSurviveGarbageOnARealConnection) {
  const int ls = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(ls, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(ls, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(ls, 1), 0);
  socklen_t len = sizeof a;
  ASSERT_EQ(::getsockname(ls, reinterpret_cast<sockaddr*>(&a), &len), 0);
  const int tx = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_EQ(::connect(tx, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const int rx = ::accept(ls, nullptr, nullptr);
  ASSERT_GE(rx, 0);

  frames_survive_garbage(tx, rx, true);
  ::close(rx);
  ::close(ls);
}

}  // namespace
}  // namespace sonoservo::protocol
