#include "can/io/slcan_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::can {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Speed {
  std::uint32_t baud;
  speed_t code;
};

constexpr Speed kSpeeds[] = {
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000},
};

/// Raw mode, no flow control; the speed when `baud` is set. A descriptor
/// that is not a tty (a socketpair in tests) is left alone.
bool configure_tty(int fd, std::uint32_t baud, std::string& error) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return errno == ENOTTY || errno == EINVAL;
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
  // VMIN 1: with O_NONBLOCK an empty tty then reads EAGAIN; VMIN 0 would read 0, which is
  // indistinguishable from a hangup.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (baud != 0) {
    const unsigned code = slcan_termios_speed(baud);
    if (code == 0) {
      error = "line speed " + std::to_string(baud) + " baud is not supported";
      return false;
    }
    ::cfsetispeed(&tio, static_cast<speed_t>(code));
    ::cfsetospeed(&tio, static_cast<speed_t>(code));
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    error = "cannot set the tty raw: " + protocol_io::errno_text(errno);
    return false;
  }
  (void)::tcflush(fd, TCIOFLUSH);
  return true;
}

}  // namespace

unsigned slcan_termios_speed(std::uint32_t baud) {
  for (const Speed& s : kSpeeds) {
    if (s.baud == baud) return static_cast<unsigned>(s.code);
  }
  return 0;
}

SlcanTransport::SlcanTransport(std::string tty, std::uint32_t bitrate_bps, std::uint32_t line_baud)
    : tty_(std::move(tty)), bitrate_bps_(bitrate_bps), line_baud_(line_baud) {
  name_ = "slcan:" + tty_;
  if (line_baud_ != 0) {
    name_ += '@';
    name_ += std::to_string(line_baud_);
  }
}

SlcanTransport::~SlcanTransport() {
  close();
}

void SlcanTransport::close() {
  if (fd_ >= 0) {
    if (state_ != BusState::kClosed) {
      (void)::write(fd_, "C\r", 2);  // best effort: take the adapter off the bus
    }
    ::close(fd_);
  }
  fd_ = -1;
  state_ = BusState::kClosed;
  restart_acks_wanted_ = 0;
}

bool SlcanTransport::open(std::string& error) {
  close();
  counters_ = {};
  decoder_ = slcan::Decoder{};
  fd_ = ::open(tty_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    error = name_ + ": cannot open " + tty_ + ": " + protocol_io::errno_text(errno);
    return false;
  }
  return start(error);
}

bool SlcanTransport::adopt_fd(int fd, std::string& error) {
  close();
  counters_ = {};
  decoder_ = slcan::Decoder{};
  fd_ = fd;
  return start(error);
}

bool SlcanTransport::start(std::string& error) {
  const auto code = slcan::bitrate_code(bitrate_bps_);
  if (!code) {
    error = name_ + ": " + std::to_string(bitrate_bps_) +
            " bit/s is not an SLCAN rate (10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M)";
    close();
    return false;
  }
  std::string tty_error;
  if (!configure_tty(fd_, line_baud_, tty_error)) {
    error = name_ + ": " + tty_error;
    close();
    return false;
  }
  out_begin_ = out_end_ = 0;
  in_begin_ = in_end_ = 0;
  decoder_.reset();
  const char bitrate_cmd[3] = {'S', *code, '\0'};
  // "C" first: an adapter still open from an earlier run refuses "S"; one already closed may
  // answer "C" with BEL, which is fine.
  if (!command("C", true, error) || !command(bitrate_cmd, false, error) ||
      !command("O", false, error)) {
    close();
    return false;
  }
  state_ = BusState::kActive;
  return true;
}

bool SlcanTransport::command(const char* cmd, bool tolerate_error, std::string& error) {
  const std::size_t len = std::strlen(cmd);
  std::array<char, 8> line{};
  std::memcpy(line.data(), cmd, len);
  line[len] = '\r';
  const std::int64_t deadline = monotonic_ns() + std::int64_t{kAckTimeoutMs} * 1'000'000;
  std::size_t written = 0;
  while (written < len + 1) {
    const ssize_t n = ::write(fd_, line.data() + written, len + 1 - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      error = name_ + ": cannot write '" + cmd + "': " + protocol_io::errno_text(errno);
      return false;
    }
    const auto left_ms = static_cast<int>((deadline - monotonic_ns()) / 1'000'000);
    if (left_ms <= 0) {
      error = name_ + ": cannot write '" + cmd + "' within " + std::to_string(kAckTimeoutMs) +
              " ms (adapter not reading)";
      return false;
    }
    pollfd p{fd_, POLLOUT, 0};
    (void)::poll(&p, 1, left_ms);
  }
  for (;;) {
    while (in_begin_ < in_end_) {
      slcan::Line reply;
      if (!decoder_.push(in_[in_begin_++], reply)) continue;
      if (reply.kind == slcan::LineKind::kOk) return true;
      if (reply.kind == slcan::LineKind::kError) {
        if (tolerate_error) return true;
        error = name_ + ": adapter refused '" + cmd + "' (BEL)";
        if (cmd[0] == 'S') error += ": bit rate " + std::to_string(bitrate_bps_) + " bit/s";
        return false;
      }
      // Frames or other lines before the ack (a bus still running): not ours, dropped.
    }
    const std::int64_t left_ns = deadline - monotonic_ns();
    if (left_ns <= 0) {
      error = name_ + ": no reply to '" + std::string(cmd) + "' within " +
              std::to_string(kAckTimeoutMs) + " ms (not an SLCAN adapter, or wrong line speed?)";
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left_ns / 1'000'000) + 1);
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd_, in_.data(), in_.size());
    if (n > 0) {
      in_begin_ = 0;
      in_end_ = static_cast<std::size_t>(n);
    } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      error = name_ + ": the tty hung up while waiting for the reply to '" + cmd + "'";
      return false;
    }
  }
}

void SlcanTransport::hang_up() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = BusState::kClosed;
  restart_acks_wanted_ = 0;
}

bool SlcanTransport::queue(const char* bytes, std::size_t n) {
  if (out_end_ + n > out_.size()) {
    // Move the unsent rest to the front (at most kOutCapacity bytes, no allocation).
    const std::size_t pending = out_end_ - out_begin_;
    std::memmove(out_.data(), out_.data() + out_begin_, pending);
    out_begin_ = 0;
    out_end_ = pending;
    if (out_end_ + n > out_.size()) return false;
  }
  std::memcpy(out_.data() + out_end_, bytes, n);
  out_end_ += n;
  return true;
}

void SlcanTransport::flush() {
  while (fd_ >= 0 && out_begin_ < out_end_) {
    const ssize_t n = ::write(fd_, out_.data() + out_begin_, out_end_ - out_begin_);
    if (n > 0) {
      out_begin_ += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && errno == EAGAIN) {
      break;
    } else {
      hang_up();
      return;
    }
  }
  if (out_begin_ == out_end_) out_begin_ = out_end_ = 0;
}

bool SlcanTransport::send(const CanFrame& frame) {
  if (state_ == BusState::kClosed || fd_ < 0) {
    ++counters_.tx_dropped;
    return false;
  }
  std::array<char, slcan::kMaxLine> line{};
  const std::size_t n = slcan::encode_frame(frame, line);
  if (n == 0 || !queue(line.data(), n)) {
    ++counters_.tx_dropped;
    return false;
  }
  ++counters_.tx_frames;
  flush();
  return true;
}

bool SlcanTransport::request_status() {
  if (state_ == BusState::kClosed || !queue("F\r", 2)) return false;
  flush();
  return true;
}

void SlcanTransport::sync_counters() {
  const slcan::DecoderCounters& d = decoder_.counters();
  counters_.rx_malformed = d.malformed + d.overlong + d.noise;
}

void SlcanTransport::on_line(const slcan::Line& line, std::span<CanFrame> out, std::size_t& count) {
  switch (line.kind) {
    case slcan::LineKind::kFrame:
      out[count++] = line.frame;
      ++counters_.rx_frames;
      break;
    case slcan::LineKind::kError:
      ++counters_.tx_dropped;  // the adapter refused a frame (its queue is full)
      break;
    case slcan::LineKind::kStatus: {
      // Lawicel status flags: bit 2 error warning, 3 data overrun, 5 error passive, 7 bus error.
      const std::uint8_t s = line.status;
      if ((s & 0x08U) != 0) ++counters_.rx_overflow;
      if ((s & 0x80U) != 0) ++counters_.error_frames;
      state_ = (s & 0x20U) != 0   ? BusState::kPassive
               : (s & 0x04U) != 0 ? BusState::kWarning
                                  : BusState::kActive;
      break;
    }
    case slcan::LineKind::kOk:
    case slcan::LineKind::kTxQueued:
    case slcan::LineKind::kCommand:
      break;
  }
}

std::size_t SlcanTransport::receive(std::span<CanFrame> out) {
  if (fd_ < 0 || restart_acks_wanted_ != 0) return 0;
  flush();
  std::size_t count = 0;
  constexpr int kMaxReadsPerCall = 16;  // bounds the time one call takes under a flood
  int reads = 0;
  while (fd_ >= 0 && count < out.size()) {
    if (in_begin_ == in_end_) {
      if (reads == kMaxReadsPerCall) break;
      ++reads;
      const ssize_t n = ::read(fd_, in_.data(), in_.size());
      if (n > 0) {
        in_begin_ = 0;
        in_end_ = static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else if (n < 0 && errno == EAGAIN) {
        break;
      } else {
        hang_up();  // EOF, EIO: the adapter went away
        break;
      }
    }
    while (in_begin_ < in_end_ && count < out.size()) {
      slcan::Line line;
      if (decoder_.push(in_[in_begin_++], line)) on_line(line, out, count);
    }
  }
  sync_counters();
  return count;
}

bool SlcanTransport::restart() {
  if (restart_acks_wanted_ != 0) return restart_step();
  if (tty_.empty()) return false;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = BusState::kClosed;
  const auto code = slcan::bitrate_code(bitrate_bps_);
  if (!code) return false;
  fd_ = ::open(tty_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return false;
  std::string ignored;
  if (!configure_tty(fd_, line_baud_, ignored)) {
    hang_up();
    return false;
  }
  out_begin_ = out_end_ = 0;
  in_begin_ = in_end_ = 0;
  decoder_.reset();
  const char cmds[] = {'C', '\r', 'S', *code, '\r', 'O', '\r'};
  (void)queue(cmds, sizeof cmds);
  flush();
  if (fd_ < 0) return false;
  restart_acks_wanted_ = 3;
  restart_start_ns_ = monotonic_ns();
  return restart_step();
}

bool SlcanTransport::restart_step() {
  flush();
  for (int reads = 0; fd_ >= 0 && reads < 16; ++reads) {
    if (in_begin_ == in_end_) {
      const ssize_t n = ::read(fd_, in_.data(), in_.size());
      if (n > 0) {
        in_begin_ = 0;
        in_end_ = static_cast<std::size_t>(n);
      } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        break;
      } else {
        hang_up();
        return false;
      }
    }
    while (in_begin_ < in_end_) {
      slcan::Line line;
      if (!decoder_.push(in_[in_begin_++], line)) continue;
      if (line.kind == slcan::LineKind::kOk ||
          (line.kind == slcan::LineKind::kError && restart_acks_wanted_ == 3)) {
        if (--restart_acks_wanted_ == 0) {
          state_ = BusState::kActive;
          sync_counters();
          return true;
        }
      } else if (line.kind == slcan::LineKind::kError) {
        hang_up();  // refused "S" or "O": start over on the next call
        return false;
      }
    }
  }
  sync_counters();
  if (fd_ >= 0 &&
      monotonic_ns() - restart_start_ns_ > std::int64_t{kRestartTimeoutMs} * 1'000'000) {
    hang_up();
  }
  return false;
}

}  // namespace sonoservo::can
