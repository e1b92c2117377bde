// CiA 301 codecs: NMT, SYNC, heartbeat, EMCY and the description tables.
#include "canopen/cia301.hpp"

#include <gtest/gtest.h>

#include "bus/fixed_text.hpp"

namespace sonoservo::canopen {
namespace {

TEST(Cia301, NmtAndSyncFrames) {
  const can::CanFrame start = nmt_frame(NmtCommand::kStart, 3);
  EXPECT_EQ(start.id, 0x000U);
  EXPECT_EQ(start.len, 2);
  EXPECT_EQ(start.data[0], 0x01);
  EXPECT_EQ(start.data[1], 3);
  EXPECT_EQ(nmt_frame(NmtCommand::kStop, 0).data[0], 0x02);
  EXPECT_EQ(nmt_frame(NmtCommand::kPreOperational, 0).data[0], 0x80);
  EXPECT_EQ(nmt_frame(NmtCommand::kResetNode, 0).data[0], 0x81);
  EXPECT_EQ(nmt_frame(NmtCommand::kResetCommunication, 0).data[0], 0x82);
  const can::CanFrame s = sync_frame();
  EXPECT_EQ(s.id, 0x080U);
  EXPECT_EQ(s.len, 0);
}

TEST(Cia301, HeartbeatDecode) {
  can::CanFrame f;
  f.id = 0x702;
  f.len = 1;
  f.data[0] = 0x85;  // toggle bit set, operational
  ASSERT_TRUE(decode_heartbeat(f).has_value());
  EXPECT_EQ(*decode_heartbeat(f), 0x05);
  EXPECT_EQ(nmt_state_name(0x05), "operational");
  EXPECT_EQ(nmt_state_name(0x7F), "pre-operational");
  EXPECT_EQ(nmt_state_name(0x00), "boot-up");
  EXPECT_EQ(nmt_state_name(0x04), "stopped");
  EXPECT_EQ(nmt_state_name(0x33), "unknown");
  f.len = 2;
  EXPECT_FALSE(decode_heartbeat(f).has_value());
}

TEST(Cia301, EmcyDecode) {
  can::CanFrame f;
  f.id = 0x083;
  f.len = 8;
  f.data = {0x10, 0x23, 0x03, 1, 2, 3, 4, 5};
  const auto e = decode_emcy(f);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->error_code, 0x2310);
  EXPECT_EQ(e->error_register, 0x03);
  EXPECT_EQ(e->manufacturer, (std::array<std::uint8_t, 5>{1, 2, 3, 4, 5}));
  f.len = 7;
  EXPECT_FALSE(decode_emcy(f).has_value());
}

TEST(Cia301, EmcyDescriptions) {
  EXPECT_EQ(emcy_description(0x0000), "error reset or no error");
  EXPECT_EQ(emcy_description(0x1000), "generic error");
  EXPECT_EQ(emcy_description(0x2310), "continuous over-current");
  EXPECT_EQ(emcy_description(0x3210), "DC-link over-voltage");
  EXPECT_EQ(emcy_description(0x3220), "DC-link under-voltage");
  EXPECT_EQ(emcy_description(0x4310), "drive temperature too high");
  EXPECT_EQ(emcy_description(0x5000), "device hardware");
  EXPECT_EQ(emcy_description(0x6000), "device software");
  EXPECT_EQ(emcy_description(0x7300), "sensor");
  EXPECT_EQ(emcy_description(0x8110), "CAN overrun (objects lost)");
  EXPECT_EQ(emcy_description(0x8120), "CAN in error passive mode");
  EXPECT_EQ(emcy_description(0x8130), "life guard error or heartbeat error");
  EXPECT_EQ(emcy_description(0x8140), "recovered from bus off");
  EXPECT_EQ(emcy_description(0x8611), "following error");
  EXPECT_EQ(emcy_description(0xFF00), "manufacturer-specific");
  // Not listed: by class.
  EXPECT_EQ(emcy_description(0x2399), "current");
  EXPECT_EQ(emcy_description(0x4444), "temperature");
  EXPECT_EQ(emcy_description(0x8199), "communication");
  EXPECT_EQ(emcy_description(0xFF42), "device-specific");
  EXPECT_EQ(emcy_description(0x0042), "unknown error code");
  EXPECT_EQ(error_register_name(0x00), "none");
  EXPECT_EQ(error_register_name(0x02), "current");
  EXPECT_EQ(error_register_name(0x80), "manufacturer");
}

TEST(Cia301, SdoAbortMessages) {
  EXPECT_EQ(sdo_abort_description(0x05030000), "toggle bit not alternated");
  EXPECT_EQ(sdo_abort_description(0x05040000), "SDO protocol timed out");
  EXPECT_EQ(sdo_abort_description(0x05040001),
            "client/server command specifier not valid or unknown");
  EXPECT_EQ(sdo_abort_description(0x06010000), "unsupported access to an object");
  EXPECT_EQ(sdo_abort_description(0x06010001), "attempt to read a write-only object");
  EXPECT_EQ(sdo_abort_description(0x06010002), "attempt to write a read-only object");
  EXPECT_EQ(sdo_abort_description(0x06020000), "object does not exist in the object dictionary");
  EXPECT_EQ(sdo_abort_description(0x06040041), "object cannot be mapped to the PDO");
  EXPECT_EQ(sdo_abort_description(0x06040042),
            "number and length of the objects to be mapped would exceed the PDO length");
  EXPECT_EQ(sdo_abort_description(0x06070010),
            "data type does not match, length of service parameter does not match");
  EXPECT_EQ(sdo_abort_description(0x06090011), "sub-index does not exist");
  EXPECT_EQ(sdo_abort_description(0x06090030),
            "invalid value for parameter (value range exceeded)");
  EXPECT_EQ(sdo_abort_description(0x08000000), "general error");
  EXPECT_EQ(sdo_abort_description(0x08000020),
            "data cannot be transferred or stored to the application");
  EXPECT_NE(sdo_abort_description(0x08000021).find("local control"), std::string_view::npos);
  EXPECT_NE(sdo_abort_description(0x08000022).find("present device state"), std::string_view::npos);
  EXPECT_EQ(sdo_abort_description(0x12345678), "unknown abort code");
}

TEST(Cia301, FixedText) {
  fw::FixedText<16> t;
  t.add("a=").dec(-42).add(' ').hex(0x1A2B, 4);
  EXPECT_EQ(t.view(), "a=-42 0x1A2B");
  t.add("0123456789");  // truncates at the capacity
  EXPECT_EQ(t.view().size(), 16U);
  fw::FixedText<24> m;
  m.dec(INT64_MIN);
  EXPECT_EQ(m.view(), "-9223372036854775808");
}

}  // namespace
}  // namespace sonoservo::canopen
