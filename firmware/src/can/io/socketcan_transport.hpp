// SocketCAN (a kernel CAN interface: can0 on a PCIe/SPI/USB controller with an in-kernel driver,
// vcan0, or slcan0 from slcand): a non-blocking CAN_RAW socket bound to one interface, receiving
// every error class. Error frames are classified (can/can_error.hpp) into state() and the
// counters and are also passed up as CanFrames with error = true.
//
// Bus-off recovery is the kernel's: bring the interface up with
//   ip link set can0 up type can bitrate 1000000 restart-ms 100
// and the driver restarts the controller 100 ms after bus-off (a CAN_ERR_RESTARTED frame then
// sets state() back to active). restart() here only reopens the socket (after the interface
// went down or away); it cannot restart the controller, which needs CAP_NET_ADMIN.
#pragma once

#include <linux/can.h>

#include <string>

#include "can/can_transport.hpp"

namespace sonoservo::can {

/// CanFrame → struct can_frame (flags into can_id, len into len/can_dlc).
can_frame to_kernel_frame(const CanFrame& f);
/// struct can_frame → CanFrame. Error frames: error = true, id = the class bits.
CanFrame from_kernel_frame(const can_frame& k);

class SocketcanTransport final : public CanTransport {
 public:
  explicit SocketcanTransport(std::string interface);
  ~SocketcanTransport() override;
  SocketcanTransport(const SocketcanTransport&) = delete;
  SocketcanTransport& operator=(const SocketcanTransport&) = delete;

  /// Errors: "socketcan:vcan9: no such CAN interface (No such device; ip link show)", "… is
  /// not a CAN interface", "… is down (ip link set … up type can bitrate …)", or the socket
  /// call that failed (no CAN support in the kernel: modprobe can-raw).
  bool open(std::string& error) override;
  void close() override;
  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<CanFrame> out) override;
  [[nodiscard]] BusState state() const override { return state_; }
  bool restart() override;
  [[nodiscard]] const TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

  /// Applies one received error frame to state() and the counters (public for tests).
  void on_error_frame(const CanFrame& f);

 private:
  bool open_socket(std::string& error);

  std::string interface_;
  std::string name_;
  int fd_ = -1;
  BusState state_ = BusState::kClosed;
  TransportCounters counters_;
  std::uint32_t kernel_drops_ = 0;  ///< last SO_RXQ_OVFL count seen
};

}  // namespace sonoservo::can
