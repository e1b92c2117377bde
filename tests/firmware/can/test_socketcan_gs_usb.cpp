// SocketCAN and gs_usb without the hardware: struct can_frame conversions, the pure constants
// against the kernel's macros, error-frame handling, and clear errors when the interface or
// the USB device is missing. Frames over a real can0/vcan0 or a real adapter are not covered
// here (no kernel CAN, no USB on the build machine): see the bring-up notes in docs/buses.md.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <gtest/gtest.h>

#include <string>

#include "can/can_error.hpp"
#include "can/gs_usb_codec.hpp"
#include "can/io/gs_usb_transport.hpp"
#include "can/io/socketcan_transport.hpp"

namespace sonoservo::can {
namespace {

TEST(CanKernelConstants, ErrorClassesEqualLinuxMacros) {
  EXPECT_EQ(err::kTxTimeout, CAN_ERR_TX_TIMEOUT);
  EXPECT_EQ(err::kLostArb, CAN_ERR_LOSTARB);
  EXPECT_EQ(err::kCrtl, CAN_ERR_CRTL);
  EXPECT_EQ(err::kProt, CAN_ERR_PROT);
  EXPECT_EQ(err::kTrx, CAN_ERR_TRX);
  EXPECT_EQ(err::kAck, CAN_ERR_ACK);
  EXPECT_EQ(err::kBusOff, CAN_ERR_BUSOFF);
  EXPECT_EQ(err::kBusError, CAN_ERR_BUSERROR);
  EXPECT_EQ(err::kRestarted, CAN_ERR_RESTARTED);
  EXPECT_EQ(err::kCnt, CAN_ERR_CNT);
  EXPECT_EQ(err::kAllClasses, CAN_ERR_MASK);
  EXPECT_EQ(err::kCrtlRxOverflow, CAN_ERR_CRTL_RX_OVERFLOW);
  EXPECT_EQ(err::kCrtlTxOverflow, CAN_ERR_CRTL_TX_OVERFLOW);
  EXPECT_EQ(err::kCrtlRxWarning, CAN_ERR_CRTL_RX_WARNING);
  EXPECT_EQ(err::kCrtlTxWarning, CAN_ERR_CRTL_TX_WARNING);
  EXPECT_EQ(err::kCrtlRxPassive, CAN_ERR_CRTL_RX_PASSIVE);
  EXPECT_EQ(err::kCrtlTxPassive, CAN_ERR_CRTL_TX_PASSIVE);
  EXPECT_EQ(err::kCrtlActive, CAN_ERR_CRTL_ACTIVE);
  EXPECT_EQ(err::kWarningThreshold, static_cast<unsigned>(CAN_ERROR_WARNING_THRESHOLD));
  EXPECT_EQ(err::kPassiveThreshold, static_cast<unsigned>(CAN_ERROR_PASSIVE_THRESHOLD));
  EXPECT_EQ(gs_usb::kEffFlag, CAN_EFF_FLAG);
  EXPECT_EQ(gs_usb::kRtrFlag, CAN_RTR_FLAG);
  EXPECT_EQ(gs_usb::kErrFlag, CAN_ERR_FLAG);
  EXPECT_EQ(gs_usb::kIdMask, CAN_EFF_MASK);
  EXPECT_EQ(kMaxStandardId, CAN_SFF_MASK);
  EXPECT_EQ(kMaxExtendedId, CAN_EFF_MASK);
}

TEST(SocketcanConversion, KernelFrames) {
  CanFrame f;
  f.id = 0x123;
  f.len = 3;
  f.data = {1, 2, 3, 0, 0, 0, 0, 0};
  can_frame k = to_kernel_frame(f);
  EXPECT_EQ(k.can_id, 0x123U);
  EXPECT_EQ(k.len, 3);
  EXPECT_EQ(k.data[2], 3);
  EXPECT_EQ(from_kernel_frame(k), f);

  f.id = 0x1234567;
  f.extended = true;
  k = to_kernel_frame(f);
  EXPECT_EQ(k.can_id, CAN_EFF_FLAG | 0x1234567U);
  EXPECT_EQ(from_kernel_frame(k), f);

  CanFrame r;
  r.id = 0x7FF;
  r.rtr = true;
  r.len = 8;
  k = to_kernel_frame(r);
  EXPECT_EQ(k.can_id, CAN_RTR_FLAG | 0x7FFU);
  EXPECT_EQ(k.len, 8);
  EXPECT_EQ(from_kernel_frame(k), r);

  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CNT;
  e.len = CAN_ERR_DLC;
  e.data[6] = 255;
  const CanFrame ef = from_kernel_frame(e);
  EXPECT_TRUE(ef.error);
  EXPECT_FALSE(ef.extended);
  EXPECT_EQ(ef.id, static_cast<std::uint32_t>(CAN_ERR_BUSOFF | CAN_ERR_CNT));
  EXPECT_EQ(ef.data[6], 255);
  EXPECT_EQ(to_kernel_frame(ef).can_id, e.can_id);

  can_frame big{};
  big.can_id = 0x10;
  big.len = 15;  // a bogus length is clamped, never overruns data[]
  EXPECT_EQ(from_kernel_frame(big).len, 8);
}

TEST(SocketcanTransport, MissingInterfaceIsAClearError) {
  SocketcanTransport t("vcan9");
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_EQ(err.rfind("socketcan:vcan9: no such CAN interface (", 0), 0U) << err;
  EXPECT_EQ(t.state(), BusState::kClosed);
  EXPECT_FALSE(t.send(CanFrame{}));
  EXPECT_EQ(t.counters().tx_dropped, 1U);
  std::array<CanFrame, 2> buf{};
  EXPECT_EQ(t.receive(buf), 0U);
  EXPECT_FALSE(t.restart());
  EXPECT_EQ(t.name(), "socketcan:vcan9");
}

TEST(SocketcanTransport, LoopbackIsNotACanInterface) {
  SocketcanTransport t("lo");
  std::string err;
  EXPECT_FALSE(t.open(err));
  // Without kernel CAN the socket call fails first; with it, lo is refused as not CAN.
  const bool not_can = err == "socketcan:lo: lo is not a CAN interface";
  const bool no_can_support = err.rfind("socketcan:lo: cannot create a CAN socket (", 0) == 0;
  EXPECT_TRUE(not_can || no_can_support) << err;
}

TEST(SocketcanTransport, ErrorFramesDriveStateAndCounters) {
  SocketcanTransport t("vcan9");
  CanFrame busoff;
  busoff.error = true;
  busoff.id = err::kBusOff;
  busoff.len = 8;
  t.on_error_frame(busoff);
  t.on_error_frame(busoff);  // still bus-off: counted once
  EXPECT_EQ(t.state(), BusState::kBusOff);
  EXPECT_EQ(t.counters().bus_off, 1U);
  EXPECT_EQ(t.counters().error_frames, 2U);
  CanFrame restarted = busoff;
  restarted.id = err::kRestarted;
  t.on_error_frame(restarted);
  EXPECT_EQ(t.state(), BusState::kActive);
  CanFrame overflow = busoff;
  overflow.id = err::kCrtl;
  overflow.data[1] = err::kCrtlRxOverflow | err::kCrtlTxWarning;
  t.on_error_frame(overflow);
  EXPECT_EQ(t.state(), BusState::kWarning);
  EXPECT_EQ(t.counters().rx_overflow, 1U);
  t.on_error_frame(busoff);
  EXPECT_EQ(t.counters().bus_off, 2U);
}

TEST(GsUsbTransport, NoDeviceIsAClearError) {
  TransportSpec spec;
  spec.kind = TransportKind::kGsUsb;
  GsUsbTransport t(spec, 1'000'000);
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("no gs_usb device found"), std::string::npos) << err;
  // libusb may not even start where there is no USB (a container): the message says so.
  if (err.find("libusb cannot start") == std::string::npos) {
    EXPECT_NE(err.find("(looked for 1d50:606f, 1209:2323, 1cd2:606f, 16d0:10b8)"),
              std::string::npos)
        << err;
  }
  EXPECT_EQ(t.state(), BusState::kClosed);
  EXPECT_FALSE(t.send(CanFrame{}));
  EXPECT_EQ(t.counters().tx_dropped, 1U);
  std::array<CanFrame, 2> buf{};
  EXPECT_EQ(t.receive(buf), 0U);
  EXPECT_FALSE(t.restart());
  EXPECT_EQ(t.tx_in_flight(), 0U);
  EXPECT_EQ(t.name(), "gs_usb");
}

TEST(GsUsbTransport, NamedDeviceAndSerialAppearInTheError) {
  TransportSpec spec;
  spec.kind = TransportKind::kGsUsb;
  spec.has_usb_id = true;
  spec.vid = 0x1d50;
  spec.pid = 0x606f;
  spec.serial = "ABC123";
  GsUsbTransport t(spec, 500'000);
  std::string err;
  EXPECT_FALSE(t.open(err));
  if (err.find("libusb cannot start") == std::string::npos) {
    EXPECT_NE(err.find("no gs_usb device found (looked for 1d50:606f with serial ABC123)"),
              std::string::npos)
        << err;
  }
  EXPECT_EQ(t.name(), "gs_usb:1d50:606f#ABC123");
}

std::array<std::uint8_t, gs_usb::kHostFrameSize> packet(const gs_usb::HostFrame& h) {
  std::array<std::uint8_t, gs_usb::kHostFrameSize> bytes{};
  EXPECT_EQ(gs_usb::pack(h, bytes), bytes.size());
  return bytes;
}

TEST(GsUsbTransport, InPacketsWithoutADevice) {
  TransportSpec spec;
  spec.kind = TransportKind::kGsUsb;
  GsUsbTransport t(spec, 1'000'000);
  CanFrame f;
  f.id = 0x181;
  f.len = 2;
  f.data = {0x12, 0x34, 0, 0, 0, 0, 0, 0};
  t.handle_in_packet(packet(gs_usb::to_host_frame(f, gs_usb::kRxEchoId, 0)));
  t.handle_in_packet(packet(gs_usb::to_host_frame(f, 3, 0)));  // an echo: not a received frame
  gs_usb::HostFrame overflowed = gs_usb::to_host_frame(f, gs_usb::kRxEchoId, 0);
  overflowed.flags = gs_usb::kFrameFlagOverflow;
  t.handle_in_packet(packet(overflowed));
  gs_usb::HostFrame busoff;
  busoff.can_id = gs_usb::kErrFlag | err::kBusOff;
  busoff.can_dlc = 8;
  t.handle_in_packet(packet(busoff));
  const std::array<std::uint8_t, 10> short_packet{};
  t.handle_in_packet(short_packet);
  std::array<CanFrame, 8> buf{};
  ASSERT_EQ(t.receive(buf), 3U);
  EXPECT_EQ(buf[0], f);
  EXPECT_EQ(buf[1], f);
  EXPECT_TRUE(buf[2].error);
  EXPECT_EQ(t.state(), BusState::kBusOff);
  EXPECT_EQ(t.counters().rx_frames, 2U);
  EXPECT_EQ(t.counters().error_frames, 1U);
  EXPECT_EQ(t.counters().bus_off, 1U);
  EXPECT_EQ(t.counters().rx_overflow, 1U);
  EXPECT_EQ(t.counters().rx_malformed, 1U);
  // A full ring drops and counts.
  for (std::size_t i = 0; i < GsUsbTransport::kRxRing + 5; ++i) {
    t.handle_in_packet(packet(gs_usb::to_host_frame(f, gs_usb::kRxEchoId, 0)));
  }
  EXPECT_EQ(t.counters().rx_overflow, 6U);
  std::size_t drained = 0;
  for (int i = 0; i < 100 && t.receive(buf) > 0; ++i) drained += 8;
  EXPECT_EQ(drained, GsUsbTransport::kRxRing);
}

}  // namespace
}  // namespace sonoservo::can
