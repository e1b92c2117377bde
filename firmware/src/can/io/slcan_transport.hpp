// SLCAN on a serial tty (CANable, USBtin, Lawicel CANUSB): the adapter's ASCII protocol
// (can/slcan_codec.hpp) over a non-blocking descriptor. open() sets the tty raw at the given
// line speed, then sends "C\r", "S<code>\r", "O\r" and waits up to kAckTimeoutMs for each ack;
// send() and receive() never block and never allocate: frames go out through a fixed output
// buffer (a partial write keeps the rest for the next call; a full buffer refuses the frame and
// counts tx_dropped), and bytes come in through a fixed input buffer and the line decoder.
// A hangup or EIO (adapter unplugged) ⇒ kClosed; restart() reopens without blocking, one step
// per call.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "can/can_transport.hpp"
#include "can/slcan_codec.hpp"

namespace sonoservo::can {

class SlcanTransport final : public CanTransport {
 public:
  /// Longest wait for each command's ack during open() [ms].
  static constexpr int kAckTimeoutMs = 200;
  /// Longest a non-blocking restart() waits for its three acks before it starts over [ms].
  static constexpr int kRestartTimeoutMs = 1000;
  /// Output buffer: about 140 extended 8-byte frames [bytes].
  static constexpr std::size_t kOutCapacity = 4096;
  static constexpr std::size_t kInCapacity = 1024;

  /// `tty`: path of the serial device; `bitrate_bps`: one of the SLCAN rates (10 k … 1 M);
  /// `line_baud`: serial speed, 0 leaves it unchanged (USB CDC adapters ignore it).
  SlcanTransport(std::string tty, std::uint32_t bitrate_bps, std::uint32_t line_baud = 0);
  ~SlcanTransport() override;
  SlcanTransport(const SlcanTransport&) = delete;
  SlcanTransport& operator=(const SlcanTransport&) = delete;

  bool open(std::string& error) override;
  void close() override;
  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<CanFrame> out) override;
  [[nodiscard]] BusState state() const override { return state_; }
  bool restart() override;
  [[nodiscard]] const TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

  /// Runs the open sequence on an already open descriptor (tests: one end of a pty), which the
  /// transport then owns. The tty is made raw where it is one. Use ttys and ptys only: writes
  /// to a socket whose peer closed would raise SIGPIPE. restart() needs a path (open()).
  bool adopt_fd(int fd, std::string& error);
  /// Queues an "F\r" status request; the reply updates state() (warning, passive, overrun).
  bool request_status();
  /// The line decoder's own counters (malformed, overlong, noise).
  [[nodiscard]] const slcan::DecoderCounters& decoder_counters() const {
    return decoder_.counters();
  }
  /// Bytes waiting in the output buffer.
  [[nodiscard]] std::size_t pending_output() const { return out_end_ - out_begin_; }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  bool start(std::string& error);
  bool command(const char* cmd, bool tolerate_error, std::string& error);
  bool queue(const char* bytes, std::size_t n);
  void flush();
  void hang_up();
  void sync_counters();
  void on_line(const slcan::Line& line, std::span<CanFrame> out, std::size_t& count);
  bool restart_step();

  std::string tty_;
  std::uint32_t bitrate_bps_;
  std::uint32_t line_baud_;
  std::string name_;
  int fd_ = -1;
  BusState state_ = BusState::kClosed;
  TransportCounters counters_;
  slcan::Decoder decoder_;

  std::array<char, kOutCapacity> out_{};
  std::size_t out_begin_ = 0;
  std::size_t out_end_ = 0;
  std::array<std::uint8_t, kInCapacity> in_{};
  std::size_t in_begin_ = 0;
  std::size_t in_end_ = 0;

  // restart(): 0 idle, else waiting for the acks of "C", "S", "O" since restart_start_ns_.
  int restart_acks_wanted_ = 0;
  std::int64_t restart_start_ns_ = 0;
};

/// The termios speed constant for `baud` (B115200 …); 0 when there is none.
unsigned slcan_termios_speed(std::uint32_t baud);

}  // namespace sonoservo::can
