// The adapter end of a pty for SlcanTransport tests: a thread that reads the master, answers
// the open sequence and records the frames the transport sends. Bounded: the thread stops
// after 20 s at most.
#pragma once

#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "can/slcan_codec.hpp"

namespace sonoservo::can::test {

using namespace std::chrono_literals;

enum class AdapterMode { kAck, kBelOnBitrate, kSilent, kAckThenStopReading };

/// The adapter end of a pty: a thread that reads the master, answers commands and records the
/// frames the transport sends. Writes to the master may come from the test thread at any time.
class FakeAdapter {
 public:
  explicit FakeAdapter(AdapterMode mode) : mode_(mode) {
    EXPECT_EQ(::openpty(&master_, &slave_, nullptr, nullptr, nullptr), 0);
    termios tio{};
    ::tcgetattr(slave_, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave_, TCSANOW, &tio);
    path_ = ::ttyname(slave_);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeAdapter() { hang_up(); }

  /// Closes the master: the transport's side sees a hangup.
  void hang_up() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    master_ = slave_ = -1;
  }
  void write(std::string_view bytes) {
    std::size_t done = 0;
    for (int tries = 0; done < bytes.size() && tries < 1000; ++tries) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n > 0)
        done += static_cast<std::size_t>(n);
      else
        std::this_thread::sleep_for(1ms);
    }
  }
  std::vector<std::string> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::vector<CanFrame> frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  /// Waits (bounded) until `n` frames arrived.
  bool wait_frames(std::size_t n) {
    for (int i = 0; i < 400; ++i) {
      if (frames().size() >= n) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  const std::string& path() const { return path_; }

 private:
  void run() {
    slcan::Decoder decoder;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      if (mode_ == AdapterMode::kAckThenStopReading && commands().size() >= 3) {
        std::this_thread::sleep_for(5ms);
        continue;
      }
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      std::array<std::uint8_t, 256> buf{};
      const ssize_t n = ::read(master_, buf.data(), buf.size());
      if (n <= 0) {
        std::this_thread::sleep_for(5ms);
        continue;
      }
      for (ssize_t i = 0; i < n; ++i) {
        slcan::Line line;
        if (!decoder.push(buf[static_cast<std::size_t>(i)], line)) continue;
        if (line.kind == slcan::LineKind::kFrame) {
          std::lock_guard<std::mutex> lock(mutex_);
          frames_.push_back(line.frame);
          continue;
        }
        if (line.kind != slcan::LineKind::kCommand) continue;
        const std::string cmd(line.text.data(), line.text_size);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          commands_.push_back(cmd);
        }
        if (mode_ == AdapterMode::kSilent) continue;
        if (mode_ == AdapterMode::kBelOnBitrate && cmd[0] == 'S') {
          write("\x07");
        } else {
          write("\r");
        }
      }
    }
  }

  AdapterMode mode_;
  int master_ = -1;
  int slave_ = -1;
  std::string path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::string> commands_;
  std::vector<CanFrame> frames_;
};

}  // namespace sonoservo::can::test
