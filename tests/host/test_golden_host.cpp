// Host side of the golden vectors: the host link, on a real loopback socket, sends the recorded
// host bytes and accepts the recorded controller frames.
#include <gtest/gtest.h>

#include <array>

#include "golden.hpp"
#include "link/host_link.hpp"
#include "test_random.hpp"

namespace sonoservo::host {
namespace {

using namespace protocol;

TEST(GoldenHost, SendsAndAcceptsTheRecordedConversation) {
  std::string error;
  const auto frames = test::load_golden(test::golden_path(), error);
  ASSERT_FALSE(frames.empty()) << error;

  protocol_io::Address any, ctl_addr, host_addr;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", 0, any, error));
  protocol_io::UdpSocket ctl;  // plays the controller: replays its recorded frames
  ASSERT_TRUE(ctl.open(any, error)) << error;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", ctl.local_port(), ctl_addr, error));
  test::DeterministicBytes rng(1);
  HostLink link(test::test_key(), EndpointConfig{}, rng.source());
  ASSERT_TRUE(link.open(ctl_addr, error)) << error;

  auto captured = [&]() {
    std::array<std::uint8_t, kMaxFrame + 1> buf{};
    std::size_t n = 0;
    for (int i = 0; i < 100; ++i) {
      if (ctl.receive(buf, n, host_addr) == protocol_io::IoStatus::kOk) {
        return test::to_hex(
            std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)));
      }
      ctl.wait_readable(10);
    }
    return std::string("(nothing)");
  };
  auto deliver = [&](const test::GoldenFrame& f) {
    EXPECT_EQ(ctl.send(f.bytes, host_addr), protocol_io::IoStatus::kOk);
    RxResult r;
    for (int i = 0; i < 100; ++i) {
      if (link.receive_one(f.time_ns, r)) return r;
      link.wait(10);
    }
    ADD_FAILURE() << "no datagram for " << f.name;
    return r;
  };

  for (const auto& f : frames) {
    if (f.name == "hello") {
      link.tick(f.time_ns);
      EXPECT_EQ(captured(), test::to_hex(f.bytes));
    } else if (f.name == "host_heartbeat") {
      link.tick(f.time_ns);
      EXPECT_EQ(captured(), test::to_hex(f.bytes));
    } else if (f.name == "cmd_startup") {
      ASSERT_TRUE(link.send(test::golden_startup(), f.time_ns).ok());
      EXPECT_EQ(captured(), test::to_hex(f.bytes));
    } else if (f.name == "goal_orientation") {
      ASSERT_TRUE(link.send(test::golden_goal_with_orientation(), f.time_ns).ok());
      EXPECT_EQ(captured(), test::to_hex(f.bytes));
    } else if (f.name == "goal_target_lost") {
      ASSERT_TRUE(link.send(test::golden_goal_target_lost(), f.time_ns).ok());
      EXPECT_EQ(captured(), test::to_hex(f.bytes));
    } else if (f.name == "goal_nan") {
      // The host refuses to encode NaN; the vector was made with send_raw. Keep the sequence
      // numbers aligned the same way.
      Goal bad = test::golden_goal_target_lost();
      bad.position_mm[0] = std::numeric_limits<float>::quiet_NaN();
      EXPECT_EQ(link.send(bad, f.time_ns).error, SendError::kInvalid);
      const auto p = test::golden_nan_goal_payload();
      std::array<std::uint8_t, kMaxFrame> out{};
      const auto s = link.endpoint().send_raw(static_cast<std::uint8_t>(MsgType::kGoal), p, out);
      EXPECT_EQ(test::to_hex(std::vector<std::uint8_t>(
                    out.begin(), out.begin() + static_cast<std::ptrdiff_t>(s.len))),
                test::to_hex(f.bytes));
    } else if (f.dir == "c2h") {
      const RxResult r = deliver(f);
      ASSERT_TRUE(r.ok()) << f.name << ": " << static_cast<int>(r.error);
      if (f.name == "welcome") {
        EXPECT_TRUE(link.endpoint().established());
      }
      if (f.name == "state") {
        const auto& s = std::get<State>(r.message);
        const State want = test::golden_state();
        EXPECT_EQ(s.mode, want.mode);
        EXPECT_EQ(s.n_joints, want.n_joints);
        EXPECT_EQ(s.loop.period_p99_ns, want.loop.period_p99_ns);
        EXPECT_EQ(s.joint_velocity[1], want.joint_velocity[1]);
      }
      if (f.name == "fault") {
        EXPECT_EQ(std::get<FaultEvent>(r.message).code, FaultCode::kTargetInvalid);
      }
      if (f.name == "nack_nan") {
        EXPECT_EQ(std::get<Nack>(r.message).reason, Reason::kNotFinite);
      }
      if (f.name == "nack_version") {
        EXPECT_EQ(std::get<Nack>(r.message).reason, Reason::kUnsupportedVersion);
        EXPECT_EQ(link.endpoint().peer_version_max(), kVersionMax);
      }
    }
  }
}

}  // namespace
}  // namespace sonoservo::host
