// SDO client against the scripted drive's SDO server: expedited and segmented, both ways;
// aborts from the server decoded into messages; timeouts and protocol errors answered with the
// client's own abort.
#include "canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <string>

#include "canopen/cia301.hpp"
#include "scripted_drive.hpp"

namespace sonoservo::canopen {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Rig {
  test::MemTransport transport;
  test::ScriptedDrive drive{3};
  SdoClient client{3, transport};
  std::int64_t now = 0;

  Rig() { boot(); }
  void boot() {
    can::CanFrame reset;
    reset.id = 0;
    reset.len = 2;
    reset.data[0] = 0x82;
    drive.on_frame(reset, now, transport.to_master);
    can::CanFrame f;
    while (transport.to_master.pop(f)) {
    }
  }
  /// Passes frames both ways until the transfer ends or `limit_ns` of simulated time.
  SdoStatus run(std::int64_t limit_ns = 500 * kMs) {
    const std::int64_t end = now + limit_ns;
    while (client.busy() && now < end) {
      can::CanFrame f;
      while (transport.to_bus.pop(f)) drive.on_frame(f, now, transport.to_master);
      while (transport.to_master.pop(f)) client.on_frame(f, now);
      now += kMs / 10;
      client.poll(now);
    }
    // Deliver a final abort, if the client sent one.
    can::CanFrame f;
    while (transport.to_bus.pop(f)) drive.on_frame(f, now, transport.to_master);
    return client.status();
  }
};

TEST(SdoClient, ExpeditedUpload) {
  Rig r;
  ASSERT_TRUE(r.client.start_upload(0x1000, 0, r.now, 100 * kMs));
  EXPECT_FALSE(r.client.start_upload(0x1000, 0, r.now, 100 * kMs));  // one at a time
  ASSERT_EQ(r.run(), SdoStatus::kDone);
  EXPECT_EQ(r.client.data().size(), 4U);
  EXPECT_EQ(r.client.data_u32(), 0x0002'0192U);
  EXPECT_EQ(r.client.message(), "node 3: SDO read 0x1000:00 done");
}

TEST(SdoClient, ExpeditedDownloadOfEachSize) {
  Rig r;
  const std::array<std::uint8_t, 4> v{0x11, 0x22, 0x33, 0x44};
  for (std::size_t n = 1; n <= 4; ++n) {
    ASSERT_TRUE(r.client.start_download(0x6040, 0, std::span(v.data(), n), r.now, 100 * kMs));
    ASSERT_EQ(r.run(), SdoStatus::kDone);
    ASSERT_EQ(r.drive.writes.size(), n);
    EXPECT_EQ(r.drive.writes.back().size, n);
  }
  EXPECT_EQ(r.drive.writes.back().value, 0x4433'2211U);
  // The first request was 0x2F (1 byte), the last 0x23 (4 bytes).
  EXPECT_EQ(r.transport.sent_log.front().data[0], 0x2F);
  EXPECT_EQ(r.transport.sent_log.back().data[0], 0x23);
  EXPECT_EQ(r.transport.sent_log.back().id, 0x603U);
}

TEST(SdoClient, SegmentedUpload) {
  Rig r;
  ASSERT_TRUE(r.client.start_upload(0x1008, 0, r.now, 100 * kMs));
  ASSERT_EQ(r.run(), SdoStatus::kDone);
  const auto d = r.client.data();
  EXPECT_EQ(std::string(d.begin(), d.end()), "Scripted drive 402");
  // Initiate + 3 segment requests (18 bytes = 7 + 7 + 4), toggles 0, 1, 0.
  ASSERT_EQ(r.transport.sent_log.size(), 4U);
  EXPECT_EQ(r.transport.sent_log[1].data[0], 0x60);
  EXPECT_EQ(r.transport.sent_log[2].data[0], 0x70);
  EXPECT_EQ(r.transport.sent_log[3].data[0], 0x60);
}

TEST(SdoClient, SegmentedDownload) {
  Rig r;
  std::array<std::uint8_t, 17> v{};
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>(0xA0 + i);
  ASSERT_TRUE(r.client.start_download(0x2000, 1, v, r.now, 100 * kMs));
  ASSERT_EQ(r.run(), SdoStatus::kDone);
  ASSERT_EQ(r.drive.writes.size(), 1U);
  EXPECT_EQ(r.drive.writes[0].size, 17);
  EXPECT_EQ(r.drive.get(0x2000, 1), 0xA3A2'A1A0U);
  // Initiate 0x21 with size 17, segments: 0x00 (7 bytes), 0x10 (7), last: t=0, n=4, c=1 → 0x09.
  ASSERT_EQ(r.transport.sent_log.size(), 4U);
  EXPECT_EQ(r.transport.sent_log[0].data[0], 0x21);
  EXPECT_EQ(r.transport.sent_log[0].data[4], 17);
  EXPECT_EQ(r.transport.sent_log[1].data[0], 0x00);
  EXPECT_EQ(r.transport.sent_log[2].data[0], 0x10);
  EXPECT_EQ(r.transport.sent_log[3].data[0], 0x09);
}

TEST(SdoClient, ServerAbortIsDecoded) {
  Rig r;
  r.drive.abort_on[(0x1600U << 8) | 1] = 0x0604'0041;
  const std::array<std::uint8_t, 4> v{0x10, 0x00, 0x40, 0x60};
  ASSERT_TRUE(r.client.start_download(0x1600, 1, v, r.now, 100 * kMs));
  ASSERT_EQ(r.run(), SdoStatus::kAborted);
  EXPECT_EQ(r.client.abort_code(), 0x0604'0041U);
  EXPECT_EQ(r.client.message(),
            "node 3: SDO write 0x1600:01 refused: object cannot be mapped to the PDO (0x06040041)");
  ASSERT_TRUE(r.client.start_upload(0x5555, 0, r.now, 100 * kMs));
  ASSERT_EQ(r.run(), SdoStatus::kAborted);
  EXPECT_EQ(r.client.message(),
            "node 3: SDO read 0x5555:00 refused: object does not exist in the object dictionary "
            "(0x06020000)");
}

TEST(SdoClient, TimeoutSendsAbort) {
  Rig r;
  r.drive.answer_sdo = false;
  ASSERT_TRUE(r.client.start_upload(0x1000, 0, r.now, 100 * kMs));
  r.now += 99 * kMs;
  r.client.poll(r.now);
  EXPECT_TRUE(r.client.busy());
  r.now += 1 * kMs;
  r.client.poll(r.now);
  EXPECT_EQ(r.client.status(), SdoStatus::kTimeout);
  EXPECT_EQ(r.client.abort_code(), kAbortTimeout);
  ASSERT_EQ(r.transport.sent_log.size(), 2U);
  EXPECT_EQ(r.transport.sent_log[1].data[0], 0x80);
  EXPECT_EQ(r.transport.sent_log[1].data[4], 0x00);
  EXPECT_EQ(r.transport.sent_log[1].data[6], 0x04);
  EXPECT_EQ(r.transport.sent_log[1].data[7], 0x05);
  EXPECT_EQ(r.client.message(), "node 3: SDO read 0x1000:00 timed out after 100 ms (no answer)");
}

TEST(SdoClient, ToggleErrorAborts) {
  Rig r;
  r.drive.wrong_toggle = true;
  ASSERT_TRUE(r.client.start_upload(0x1008, 0, r.now, 100 * kMs));
  ASSERT_EQ(r.run(), SdoStatus::kProtocolError);
  EXPECT_EQ(r.client.abort_code(), kAbortToggle);
  ASSERT_EQ(r.drive.aborts_received.size(), 1U);
  EXPECT_EQ(r.drive.aborts_received[0], kAbortToggle);
}

TEST(SdoClient, UnexpectedAndShortFrames) {
  Rig r;
  can::CanFrame f;
  f.id = 0x583;
  f.len = 8;
  f.data[0] = 0x60;
  EXPECT_TRUE(r.client.on_frame(f, 0));  // no transfer running
  EXPECT_EQ(r.client.unexpected_frames(), 1U);
  f.id = 0x584;
  EXPECT_FALSE(r.client.on_frame(f, 0));  // another node's
  ASSERT_TRUE(r.client.start_upload(0x1000, 0, 0, 100 * kMs));
  f.id = 0x583;
  f.len = 3;
  EXPECT_TRUE(r.client.on_frame(f, 0));
  EXPECT_EQ(r.client.unexpected_frames(), 2U);
  EXPECT_TRUE(r.client.busy());
  // A download response to an upload: protocol error, client abort 0x05040001.
  f.len = 8;
  f.data = {0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0};
  EXPECT_TRUE(r.client.on_frame(f, 0));
  EXPECT_EQ(r.client.status(), SdoStatus::kProtocolError);
  EXPECT_EQ(r.client.abort_code(), kAbortCommand);
  // Wrong index echoed: general error.
  ASSERT_TRUE(r.client.start_upload(0x1000, 0, 0, 100 * kMs));
  f.data = {0x43, 0x01, 0x10, 0x00, 1, 2, 3, 4};
  r.client.on_frame(f, 0);
  EXPECT_EQ(r.client.status(), SdoStatus::kProtocolError);
  EXPECT_EQ(r.client.abort_code(), kAbortGeneral);
}

TEST(SdoClient, RefusesBadRequests) {
  Rig r;
  EXPECT_FALSE(r.client.start_download(0x2000, 0, {}, 0, kMs));
  std::array<std::uint8_t, kMaxSdoData + 1> big{};
  EXPECT_FALSE(r.client.start_download(0x2000, 0, big, 0, kMs));
  SdoClient unbound;
  EXPECT_TRUE(unbound.start_upload(0x1000, 0, 0, kMs));
  EXPECT_EQ(unbound.status(), SdoStatus::kSendFailed);
}

}  // namespace
}  // namespace sonoservo::canopen
