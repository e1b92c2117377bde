// The one interface the CANopen master drives a CAN adapter through: SocketCAN, SLCAN (a
// serial tty) and gs_usb (libusb) all provide it. open() runs at start-up (may block, may
// allocate); send() and receive() are non-blocking and allocation-free, safe to call from the
// 1 kHz loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "can/can_frame.hpp"

namespace sonoservo::can {

/// Controller state of the adapter (ISO 11898-1 fault confinement).
enum class BusState : std::uint8_t {
  kActive,   ///< error active: normal
  kWarning,  ///< an error counter reached 96
  kPassive,  ///< an error counter reached 128
  kBusOff,   ///< transmit error counter passed 255: the controller left the bus
  kClosed,   ///< not open, or the device went away (unplugged, tty hung up)
};

/// Counters every transport keeps (monotonic, since open()).
struct TransportCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_dropped = 0;    ///< send() refused: adapter or kernel queue full
  std::uint64_t rx_malformed = 0;  ///< wire data that did not decode (dropped)
  std::uint64_t rx_overflow = 0;   ///< frames the adapter or our buffer lost
  std::uint64_t error_frames = 0;  ///< error reports from the controller
  std::uint64_t bus_off = 0;       ///< times the controller went bus-off
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  /// Opens and starts the adapter. False with `error` naming the device and the cause.
  virtual bool open(std::string& error) = 0;
  virtual void close() = 0;
  /// Queues one frame. False (and counted in tx_dropped) when it cannot be queued now.
  virtual bool send(const CanFrame& frame) = 0;
  /// Moves up to out.size() received frames into `out`; returns how many. Never blocks.
  virtual std::size_t receive(std::span<CanFrame> out) = 0;
  [[nodiscard]] virtual BusState state() const = 0;
  /// After bus-off or a lost device: try to bring the adapter back. Non-blocking where the
  /// transport allows; false while it is not back yet.
  virtual bool restart() = 0;
  [[nodiscard]] virtual const TransportCounters& counters() const = 0;
  /// "slcan:/dev/ttyACM0@1000000", "socketcan:can0", "gs_usb:1d50:606f#0": for messages.
  [[nodiscard]] virtual const std::string& name() const = 0;
};

}  // namespace sonoservo::can
