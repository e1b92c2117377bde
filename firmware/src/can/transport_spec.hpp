// The transport spec string a board file or the command line names a CAN adapter with:
//   slcan:/dev/ttyACM0[@921600]     SLCAN on a tty, optional serial line speed [baud]
//   socketcan:can0                  a SocketCAN interface (can0, vcan0, slcan0, …)
//   gs_usb[:1d50:606f][#SERIAL]     a gs_usb (candleLight) device by VID:PID and serial
// Pure parsing (no OS headers); io/make_transport.hpp builds the transport from it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace sonoservo::can {

enum class TransportKind : std::uint8_t { kSlcan, kSocketcan, kGsUsb };

struct TransportSpec {
  TransportKind kind = TransportKind::kSocketcan;
  std::string device;           ///< slcan: tty path; socketcan: interface name
  std::uint32_t line_baud = 0;  ///< slcan: serial line speed [baud], 0 = leave as is
  bool has_usb_id = false;      ///< gs_usb: look only for vid:pid
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string serial;        ///< gs_usb: USB serial number, empty = any
  std::uint8_t channel = 0;  ///< gs_usb: channel of a multi-channel device

  friend bool operator==(const TransportSpec&, const TransportSpec&) = default;
};

/// Parses `text`; nullopt with `error` set ("transport spec 'x': unknown kind 'foo' (slcan,
/// socketcan, gs_usb)") when it is not one of the forms above.
std::optional<TransportSpec> parse_transport_spec(std::string_view text, std::string& error);

/// The canonical spec string of `spec` (parse_transport_spec of it gives `spec` back).
std::string to_string(const TransportSpec& spec);

}  // namespace sonoservo::can
