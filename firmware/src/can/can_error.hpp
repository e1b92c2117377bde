// SocketCAN error frames (linux/can/error.h), classified without Linux headers: what the
// controller's state is after one, and a short English description for logs and fault
// messages. SocketCAN delivers them with CAN_ERR_FLAG in can_id; gs_usb adapters send the same
// layout. In a CanFrame an error frame has error = true, id = the class bits, len = 8.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "can/can_frame.hpp"
#include "can/can_transport.hpp"

namespace sonoservo::can::err {

/// Error class bits in the identifier (CAN_ERR_* of linux/can/error.h).
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArb = 0x002;  ///< data[0]: bit position
inline constexpr std::uint32_t kCrtl = 0x004;     ///< controller problems: data[1]
inline constexpr std::uint32_t kProt = 0x008;     ///< protocol violations: data[2], data[3]
inline constexpr std::uint32_t kTrx = 0x010;      ///< transceiver status: data[4]
inline constexpr std::uint32_t kAck = 0x020;      ///< no ACK on transmission
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;  ///< controller restarted after bus-off
inline constexpr std::uint32_t kCnt = 0x200;        ///< data[6], data[7] hold the counters
/// Every error class: the value for CAN_RAW_ERR_FILTER (CAN_ERR_MASK).
inline constexpr std::uint32_t kAllClasses = 0x1FFF'FFFF;

/// data[1] bits of a kCrtl frame (CAN_ERR_CRTL_*).
inline constexpr std::uint8_t kCrtlRxOverflow = 0x01;
inline constexpr std::uint8_t kCrtlTxOverflow = 0x02;
inline constexpr std::uint8_t kCrtlRxWarning = 0x04;
inline constexpr std::uint8_t kCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kCrtlRxPassive = 0x10;
inline constexpr std::uint8_t kCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kCrtlActive = 0x40;

/// Error-counter thresholds of ISO 11898-1 fault confinement.
inline constexpr unsigned kWarningThreshold = 96;
inline constexpr unsigned kPassiveThreshold = 128;

/// What one error frame says.
struct ErrorInfo {
  std::uint32_t classes = 0;      ///< class bits present
  std::optional<BusState> state;  ///< the new controller state, when the frame says one
  std::uint8_t tx_errors = 0;     ///< transmit error counter (data[6])
  std::uint8_t rx_errors = 0;     ///< receive error counter (data[7])
  bool rx_overflow = false;       ///< the controller lost received frames
  bool bus_off = false;           ///< the controller went bus-off
};

/// Classifies an error frame (f.error must be set; other frames give an empty ErrorInfo).
/// A state comes from, in order: bus-off, restarted (→ active), controller passive / warning
/// / active bits; without those bits, from the counters when kCnt is set.
[[nodiscard]] ErrorInfo classify(const CanFrame& f);

/// Applies one error frame to a transport's state and counters: error_frames, rx_overflow,
/// bus_off (counted on the transition into bus-off), and the state when the frame gives one.
void apply(const CanFrame& f, BusState& state, TransportCounters& counters);

/// Longest text describe() writes, including its terminating NUL.
inline constexpr std::size_t kMaxDescription = 160;

/// Writes a short English description ("bus-off; tx errors 255, rx errors 0") into `out`,
/// NUL-terminated and truncated to out.size(); returns its length. No allocation.
std::size_t describe(const CanFrame& f, std::span<char> out);

/// Name of a state ("active", "warning", "passive", "bus-off", "closed").
[[nodiscard]] const char* state_name(BusState s);

}  // namespace sonoservo::can::err
