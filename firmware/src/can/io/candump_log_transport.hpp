// A CanTransport decorator that records every frame sent and received (error frames included)
// in candump -l format (can/candump_format.hpp), readable by canplayer, log2asc and the
// replay tests. The real-time thread only copies {CLOCK_REALTIME time, frame} into a
// fixed-capacity single-producer/single-consumer ring; a writer thread formats and writes the
// file. A full ring drops the record and counts it (log_dropped()); close() drains the ring,
// joins the writer and reports drops on stderr. send() and receive() must be called from one
// thread (the single producer), as the CANopen master does.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "can/can_transport.hpp"

namespace sonoservo::can {

class CandumpLogTransport final : public CanTransport {
 public:
  static constexpr std::size_t kRingCapacity = 4096;  ///< records [frames]

  /// `interface`: the name written in each line ("can0"); `path`: the log file (truncated).
  CandumpLogTransport(std::unique_ptr<CanTransport> inner, std::string path,
                      std::string interface = "can0");
  ~CandumpLogTransport() override;
  CandumpLogTransport(const CandumpLogTransport&) = delete;
  CandumpLogTransport& operator=(const CandumpLogTransport&) = delete;

  /// Opens the log file, starts the writer, then opens the inner transport.
  bool open(std::string& error) override;
  /// Closes the inner transport, drains the ring into the file and closes it.
  void close() override;
  bool send(const CanFrame& frame) override;
  std::size_t receive(std::span<CanFrame> out) override;
  [[nodiscard]] BusState state() const override { return inner_->state(); }
  bool restart() override { return inner_->restart(); }
  [[nodiscard]] const TransportCounters& counters() const override { return inner_->counters(); }
  [[nodiscard]] const std::string& name() const override { return inner_->name(); }

  /// Records lost because the ring was full.
  [[nodiscard]] std::uint64_t log_dropped() const { return dropped_.load(); }
  /// Records written to the file so far.
  [[nodiscard]] std::uint64_t log_written() const { return written_.load(); }
  [[nodiscard]] CanTransport& inner() { return *inner_; }

 private:
  struct Record {
    std::int64_t time_ns;
    CanFrame frame;
  };
  void record(const CanFrame& f);
  void writer_loop();
  void stop_writer();

  std::unique_ptr<CanTransport> inner_;
  std::string path_;
  std::string interface_;
  std::FILE* file_ = nullptr;
  std::thread writer_;
  std::atomic<bool> running_{false};
  std::unique_ptr<Record[]> ring_;    // kRingCapacity records, allocated in the constructor
  std::atomic<std::size_t> head_{0};  ///< consumer position (monotonic)
  std::atomic<std::size_t> tail_{0};  ///< producer position (monotonic)
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
};

}  // namespace sonoservo::can
