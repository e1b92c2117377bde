// One classic CAN 2.0 frame as every transport (SocketCAN, SLCAN, gs_usb) and the CANopen layer
// see it. Plain data, no OS headers: the transports convert to and from their wire formats.
#pragma once

#include <array>
#include <cstdint>

namespace sonoservo::can {

/// Largest identifier of a standard (11-bit) and an extended (29-bit) frame.
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFF'FFFF;

struct CanFrame {
  std::uint32_t id = 0;   ///< 11-bit or (extended) 29-bit identifier
  std::uint8_t len = 0;   ///< data length 0 … 8 [bytes]
  bool extended = false;  ///< 29-bit identifier
  bool rtr = false;       ///< remote transmission request (no data)
  bool error = false;     ///< an error frame reported by the adapter (see can_error.hpp)
  std::array<std::uint8_t, 8> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

/// True when the frame's fields are within range (id fits its format, len ≤ 8).
[[nodiscard]] constexpr bool valid(const CanFrame& f) {
  return f.len <= 8 && f.id <= (f.extended ? kMaxExtendedId : kMaxStandardId);
}

/// Bits a frame occupies on the wire at worst-case bit stuffing (ISO 11898-1: SOF, arbitration,
/// control, data, CRC, delimiters, ACK, EOF and the 3-bit intermission). Used for bus-load
/// figures; stuff bits are counted over the stuffable region, one per 4 bits at worst.
[[nodiscard]] constexpr unsigned wire_bits_worst(const CanFrame& f) {
  const unsigned data_bits = 8U * (f.rtr ? 0U : f.len);
  // Stuffable region: SOF .. CRC. Standard: 1+11+1+1+1+4 + data + 15 = 34 + data;
  // extended: 1+11+1+1+18+1+2+4 + data + 15 = 54 + data.
  const unsigned stuffable = (f.extended ? 54U : 34U) + data_bits;
  const unsigned stuff = (stuffable - 1U) / 4U;
  // Fixed tail: CRC delimiter, ACK slot, ACK delimiter, 7-bit EOF, 3-bit intermission = 13.
  return stuffable + stuff + 13U;
}

}  // namespace sonoservo::can
