// Transport spec strings: every accepted form, the canonical round trip, and the errors.
#include "can/transport_spec.hpp"

#include <gtest/gtest.h>

#include <string>

namespace sonoservo::can {
namespace {

TransportSpec parse_ok(std::string_view text) {
  std::string err;
  const auto spec = parse_transport_spec(text, err);
  EXPECT_TRUE(spec.has_value()) << text << ": " << err;
  return spec.value_or(TransportSpec{});
}

std::string parse_error(std::string_view text) {
  std::string err;
  EXPECT_FALSE(parse_transport_spec(text, err).has_value()) << text;
  return err;
}

TEST(CanTransportSpec, Slcan) {
  TransportSpec s = parse_ok("slcan:/dev/ttyACM0");
  EXPECT_EQ(s.kind, TransportKind::kSlcan);
  EXPECT_EQ(s.device, "/dev/ttyACM0");
  EXPECT_EQ(s.line_baud, 0U);
  s = parse_ok("slcan:/dev/serial/by-id/usb-CANable_x-if00@921600");
  EXPECT_EQ(s.device, "/dev/serial/by-id/usb-CANable_x-if00");
  EXPECT_EQ(s.line_baud, 921600U);
}

TEST(CanTransportSpec, Socketcan) {
  const TransportSpec s = parse_ok("socketcan:can0");
  EXPECT_EQ(s.kind, TransportKind::kSocketcan);
  EXPECT_EQ(s.device, "can0");
  EXPECT_EQ(parse_ok("socketcan:vcan15").device, "vcan15");
}

TEST(CanTransportSpec, GsUsb) {
  TransportSpec s = parse_ok("gs_usb");
  EXPECT_EQ(s.kind, TransportKind::kGsUsb);
  EXPECT_FALSE(s.has_usb_id);
  EXPECT_TRUE(s.serial.empty());
  s = parse_ok("gs_usb:1d50:606F");
  EXPECT_TRUE(s.has_usb_id);
  EXPECT_EQ(s.vid, 0x1d50);
  EXPECT_EQ(s.pid, 0x606f);
  s = parse_ok("gs_usb#004C00385346501020373733");
  EXPECT_FALSE(s.has_usb_id);
  EXPECT_EQ(s.serial, "004C00385346501020373733");
  s = parse_ok("gs_usb:1209:2323#ABC");
  EXPECT_EQ(s.vid, 0x1209);
  EXPECT_EQ(s.pid, 0x2323);
  EXPECT_EQ(s.serial, "ABC");
}

TEST(CanTransportSpec, CanonicalRoundTrip) {
  for (const char* text : {"slcan:/dev/ttyACM0", "slcan:/dev/ttyUSB1@115200", "socketcan:can0",
                           "gs_usb", "gs_usb:1d50:606f", "gs_usb#X1", "gs_usb:16d0:10b8#7"}) {
    const TransportSpec s = parse_ok(text);
    EXPECT_EQ(to_string(s), text);
    EXPECT_EQ(parse_ok(to_string(s)), s);
  }
}

TEST(CanTransportSpec, Errors) {
  EXPECT_EQ(parse_error("foo:bar"),
            "transport spec 'foo:bar': unknown kind 'foo' (slcan, socketcan, gs_usb)");
  EXPECT_EQ(parse_error(""), "transport spec '': no kind (slcan, socketcan, gs_usb)");
  EXPECT_NE(parse_error("slcan").find("slcan needs a tty path"), std::string::npos);
  EXPECT_NE(parse_error("slcan:").find("slcan needs a tty path"), std::string::npos);
  EXPECT_NE(parse_error("slcan:/dev/ttyACM0@").find("bad line speed ''"), std::string::npos);
  EXPECT_NE(parse_error("slcan:/dev/ttyACM0@fast").find("bad line speed 'fast'"),
            std::string::npos);
  EXPECT_NE(parse_error("slcan:/dev/ttyACM0@0").find("bad line speed"), std::string::npos);
  EXPECT_NE(parse_error("socketcan").find("needs an interface name"), std::string::npos);
  EXPECT_NE(parse_error("socketcan:").find("needs an interface name"), std::string::npos);
  EXPECT_NE(parse_error("socketcan:averyverylongname0").find("longer than 15"), std::string::npos);
  EXPECT_NE(parse_error("socketcan:can/0").find("bad interface name"), std::string::npos);
  EXPECT_NE(parse_error("gs_usb:1d50").find("bad USB id '1d50'"), std::string::npos);
  EXPECT_NE(parse_error("gs_usb:1d5:606f").find("bad USB id"), std::string::npos);
  EXPECT_NE(parse_error("gs_usb:zzzz:606f").find("bad USB id"), std::string::npos);
  EXPECT_NE(parse_error("gs_usb#").find("empty serial"), std::string::npos);
  EXPECT_NE(parse_error("gs_usbx").find("unknown kind 'gs_usbx'"), std::string::npos);
}

}  // namespace
}  // namespace sonoservo::can
