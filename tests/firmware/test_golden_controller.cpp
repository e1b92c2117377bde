// Firmware side of the golden vectors: the controller link, on a real loopback socket, answers
// the recorded host frames with the recorded controller bytes and decodes the recorded values.
#include <gtest/gtest.h>

#include <array>
#include <map>

#include "golden.hpp"
#include "link/controller_link.hpp"
#include "test_random.hpp"

namespace sonoservo::fw {
namespace {

using namespace protocol;

TEST(GoldenController, AnswersAndDecodesTheRecordedConversation) {
  std::string error;
  const auto frames = test::load_golden(test::golden_path(), error);
  ASSERT_FALSE(frames.empty()) << error;
  std::map<std::string, std::vector<std::uint8_t>> by_name;
  for (const auto& f : frames) by_name[f.name] = f.bytes;

  test::DeterministicBytes rng(1001);
  ControllerLink link(test::test_key(), EndpointConfig{}, rng.source());
  protocol_io::Address any, host_addr;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", 0, any, error)) << error;
  ASSERT_TRUE(link.open(any, error)) << error;
  protocol_io::UdpSocket host;  // stands where the host would: receives the replies
  ASSERT_TRUE(host.open(any, error)) << error;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", host.local_port(), host_addr, error));

  auto reply_bytes = [&host]() {
    std::array<std::uint8_t, kMaxFrame + 1> buf{};
    std::size_t n = 0;
    protocol_io::Address from;
    for (int i = 0; i < 100; ++i) {
      if (host.receive(buf, n, from) == protocol_io::IoStatus::kOk) {
        return std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
      }
      host.wait_readable(10);
    }
    return std::vector<std::uint8_t>{};
  };

  Inbox in;
  for (const auto& f : frames) {
    const std::string want = test::to_hex(f.bytes);
    if (f.dir == "c2h") {
      // Frames the controller originates: make the firmware send them and compare the bytes.
      // (WELCOME and the NACKs are replies, checked where their trigger is processed.)
      bool sent = true;
      if (f.name == "ctl_heartbeat")
        link.tick(f.time_ns);
      else if (f.name == "ack_startup")
        sent = link.send(test::golden_ack(), f.time_ns);
      else if (f.name == "state")
        sent = link.send(test::golden_state(), f.time_ns);
      else if (f.name == "fault")
        sent = link.send(test::golden_fault(), f.time_ns);
      else
        continue;
      ASSERT_TRUE(sent) << f.name;
      EXPECT_EQ(test::to_hex(reply_bytes()), want) << f.name;
      continue;
    }
    in.clear();
    link.process(f.bytes, host_addr, f.time_ns, in);
    if (f.name == "hello") {
      EXPECT_EQ(test::to_hex(reply_bytes()), test::to_hex(by_name["welcome"]));
    } else if (f.name == "host_heartbeat") {
      EXPECT_TRUE(in.session_opened);
    } else if (f.name == "cmd_startup") {
      ASSERT_EQ(in.n_commands, 1U);
      EXPECT_EQ(in.commands[0].code, CommandCode::kStartup);
      EXPECT_EQ(in.commands[0].request_id, test::golden_startup().request_id);
    } else if (f.name == "goal_orientation") {
      ASSERT_TRUE(in.has_goal);
      const Goal g = test::golden_goal_with_orientation();
      EXPECT_EQ(in.goal.goal_id, g.goal_id);
      EXPECT_EQ(in.goal.position_mm, g.position_mm);
      EXPECT_NEAR(in.goal.orientation_wxyz[2], g.orientation_wxyz[2], 1e-4F);
      EXPECT_NEAR(in.goal.speed_limit_mm_s, g.speed_limit_mm_s, 0.05F);
    } else if (f.name == "goal_target_lost") {
      ASSERT_TRUE(in.has_goal);
      EXPECT_FALSE(in.goal.target_valid);
      EXPECT_EQ(in.goal.frame, FrameId::kImage);
    } else if (f.name == "goal_nan") {
      EXPECT_FALSE(in.has_goal);
      EXPECT_EQ(test::to_hex(reply_bytes()), test::to_hex(by_name["nack_nan"]));
    } else if (f.name == "version2_probe") {
      EXPECT_EQ(test::to_hex(reply_bytes()), test::to_hex(by_name["nack_version"]));
    }
  }
  EXPECT_EQ(link.endpoint().counters().rx_bad_field, 1U);
  EXPECT_EQ(link.endpoint().counters().rx_bad_version, 1U);
}

}  // namespace
}  // namespace sonoservo::fw
