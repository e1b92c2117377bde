// gs_usb over libusb (candleLight, CANable with candleLight firmware, and other adapters of the
// Linux gs_usb driver), without the kernel driver: for machines where gs_usb.ko is missing, or
// to own the adapter from the controller process. open() finds the device by VID:PID (default
// list below) and optional serial, claims interface 0 (detaching the kernel driver), sends
// HOST_FORMAT, reads DEVICE_CONFIG and BT_CONST, computes and sets BITTIMING
// (can/gs_usb_codec.hpp) and starts the channel. Frames move through a small pool of
// asynchronous bulk transfers submitted at open; send() and receive() run libusb's event
// handling with a zero timeout, so neither blocks. A sent frame occupies one of kTxSlots until
// the device echoes its echo_id back (it reached the bus): with all slots busy send() refuses.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "can/can_transport.hpp"
#include "can/gs_usb_codec.hpp"
#include "can/transport_spec.hpp"

struct libusb_context;
struct libusb_device_handle;
struct libusb_transfer;

namespace sonoservo::can {

/// A USB vendor:product id pair.
struct UsbId {
  std::uint16_t vid;
  std::uint16_t pid;
};

/// Devices looked for when the spec names none: candleLight (1d50:606f), CANable with gs_usb
/// firmware (1209:2323), CES CANext FD (1cd2:606f), ABE CANdebugger FD (16d0:10b8).
inline constexpr std::array<UsbId, 4> kGsUsbDefaultIds = {
    {{0x1d50, 0x606f}, {0x1209, 0x2323}, {0x1cd2, 0x606f}, {0x16d0, 0x10b8}}};

class GsUsbTransport final : public CanTransport {
 public:
  static constexpr std::size_t kRxTransfers = 8;
  static constexpr std::size_t kTxSlots = 8;
  static constexpr std::size_t kRxRing = 256;     ///< received frames not yet taken [frames]
  static constexpr std::size_t kBufferSize = 64;  ///< one full-speed bulk packet [bytes]
  static constexpr unsigned kControlTimeoutMs = 500;

  /// `spec`: a gs_usb spec (VID:PID, serial, channel); `bitrate_bps`: nominal bit rate.
  GsUsbTransport(const TransportSpec& spec, std::uint32_t bitrate_bps);
  ~GsUsbTransport() override;
  GsUsbTransport(const GsUsbTransport&) = delete;
  GsUsbTransport& operator=(const GsUsbTransport&) = delete;

  bool open(std::string& error) override;
  void close() override;
  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<CanFrame> out) override;
  [[nodiscard]] BusState state() const override { return state_; }
  /// Reopens the device (control transfers: blocks a few ms, up to kControlTimeoutMs each).
  bool restart() override;
  [[nodiscard]] const TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

  /// The bit timing set at the last open() (for logs).
  [[nodiscard]] const gs_usb::BitTiming& bit_timing() const { return timing_; }
  /// Frames sent that the device has not echoed yet.
  [[nodiscard]] std::size_t tx_in_flight() const;

  /// One packet from the bulk IN endpoint: an echo frees its tx slot, a received frame goes to
  /// the ring (error frames also update state() and the counters). Called by the rx
  /// completion; public so that tests can drive it without a device.
  void handle_in_packet(std::span<const std::uint8_t> packet);

  // libusb completion callbacks (called from inside send()/receive()/close()).
  static void rx_callback(libusb_transfer* t);
  static void tx_callback(libusb_transfer* t);

 private:
  bool find_device(std::string& error);
  bool configure(std::string& error);
  bool control_out(gs_usb::Request req, std::uint16_t value, std::span<std::uint8_t> data,
                   std::string& error);
  bool control_in(gs_usb::Request req, std::uint16_t value, std::span<std::uint8_t> data,
                  std::string& error);
  void pump();
  void on_rx(libusb_transfer* t);
  void on_tx(libusb_transfer* t);
  void release();

  TransportSpec spec_;
  std::uint32_t bitrate_bps_;
  std::string name_;
  BusState state_ = BusState::kClosed;
  TransportCounters counters_;
  gs_usb::BitTiming timing_;

  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  bool claimed_ = false;

  std::array<libusb_transfer*, kRxTransfers> rx_{};
  std::array<std::array<std::uint8_t, kBufferSize>, kRxTransfers> rx_buf_{};
  std::array<bool, kRxTransfers> rx_busy_{};
  std::array<libusb_transfer*, kTxSlots> tx_{};
  std::array<std::array<std::uint8_t, kBufferSize>, kTxSlots> tx_buf_{};
  std::array<bool, kTxSlots> tx_submitted_{};  ///< OUT transfer not completed yet
  std::array<bool, kTxSlots> tx_awaiting_echo_{};

  std::array<CanFrame, kRxRing> ring_{};
  std::size_t ring_head_ = 0;  ///< next to take
  std::size_t ring_size_ = 0;
};

}  // namespace sonoservo::can
