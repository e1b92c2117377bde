// The host link only listens to its controller's address.
#include <gtest/gtest.h>

#include <array>

#include "link/host_link.hpp"
#include "test_random.hpp"

namespace sonoservo::host {
namespace {

TEST(HostLink, DatagramsFromOtherAddressesAreDroppedAndCounted) {
  std::string error;
  protocol_io::Address any, ctl_addr, host_addr;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", 0, any, error));
  protocol_io::UdpSocket ctl, stranger;
  ASSERT_TRUE(ctl.open(any, error));
  ASSERT_TRUE(stranger.open(any, error));
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", ctl.local_port(), ctl_addr, error));
  test::DeterministicBytes rng(3);
  HostLink link(test::test_key(), {}, rng.source());
  ASSERT_TRUE(link.open(ctl_addr, error));
  link.tick(0);  // HELLO: lets us learn the host's address
  std::array<std::uint8_t, protocol::kMaxFrame + 1> buf{};
  std::size_t n = 0;
  for (int i = 0; i < 100 && ctl.receive(buf, n, host_addr) != protocol_io::IoStatus::kOk; ++i) {
    ctl.wait_readable(10);
  }
  ASSERT_TRUE(host_addr.valid());
  const std::array<std::uint8_t, 8> junk{1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_EQ(stranger.send(junk, host_addr), protocol_io::IoStatus::kOk);
  ASSERT_EQ(ctl.send(junk, host_addr), protocol_io::IoStatus::kOk);
  protocol::RxResult r;
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    got = link.receive_one(0, r);
    if (!got) link.wait(10);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(r.error, protocol::RxError::kShort);  // the controller's datagram, judged
  EXPECT_EQ(link.foreign_datagrams(), 1U);        // the stranger's, dropped unread
}

}  // namespace
}  // namespace sonoservo::host
