#include "can/io/candump_log_transport.hpp"

#include <time.h>

#include <cerrno>
#include <chrono>
#include <utility>

#include "can/candump_format.hpp"
#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::can {
namespace {

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// How long the writer sleeps when the ring is empty.
constexpr std::chrono::milliseconds kWriterIdle{2};

}  // namespace

CandumpLogTransport::CandumpLogTransport(std::unique_ptr<CanTransport> inner, std::string path,
                                         std::string interface)
    : inner_(std::move(inner)),
      path_(std::move(path)),
      interface_(std::move(interface)),
      ring_(std::make_unique<Record[]>(kRingCapacity)) {}

CandumpLogTransport::~CandumpLogTransport() {
  close();
}

bool CandumpLogTransport::open(std::string& error) {
  close();
  if (interface_.empty() || interface_.size() > candump::kMaxInterface) {
    error = "candump log " + path_ + ": bad interface name '" + interface_ + "'";
    return false;
  }
  file_ = std::fopen(path_.c_str(), "w");
  if (file_ == nullptr) {
    error = "candump log " + path_ + ": cannot open: " + protocol_io::errno_text(errno);
    return false;
  }
  head_ = 0;
  tail_ = 0;
  dropped_ = 0;
  written_ = 0;
  running_ = true;
  writer_ = std::thread([this] { writer_loop(); });
  if (!inner_->open(error)) {
    stop_writer();
    return false;
  }
  return true;
}

void CandumpLogTransport::stop_writer() {
  running_ = false;
  if (writer_.joinable()) writer_.join();
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  if (dropped_.load() != 0) {
    std::fprintf(stderr, "candump log %s: %llu frames not logged (ring of %zu full)\n",
                 path_.c_str(), static_cast<unsigned long long>(dropped_.load()), kRingCapacity);
  }
}

void CandumpLogTransport::close() {
  inner_->close();
  if (file_ != nullptr || writer_.joinable()) stop_writer();
}

void CandumpLogTransport::record(const CanFrame& f) {
  if (!running_.load(std::memory_order_relaxed)) return;
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - head_.load(std::memory_order_acquire) >= kRingCapacity) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  ring_[tail % kRingCapacity] = Record{realtime_ns(), f};
  tail_.store(tail + 1, std::memory_order_release);
}

bool CandumpLogTransport::send(const CanFrame& frame) {
  const bool ok = inner_->send(frame);
  if (ok) record(frame);
  return ok;
}

std::size_t CandumpLogTransport::receive(std::span<CanFrame> out) {
  const std::size_t n = inner_->receive(out);
  for (std::size_t i = 0; i < n; ++i) record(out[i]);
  return n;
}

void CandumpLogTransport::writer_loop() {
  std::array<char, candump::kMaxLine> line{};
  bool dirty = false;
  for (;;) {
    const bool keep_running = running_.load(std::memory_order_acquire);
    std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    while (head != tail) {
      const Record& r = ring_[head % kRingCapacity];
      const std::size_t n = candump::format(r.time_ns, interface_, r.frame, line);
      if (n > 0 && std::fwrite(line.data(), 1, n, file_) == n) {
        written_.fetch_add(1, std::memory_order_relaxed);
        dirty = true;
      }
      ++head;
      head_.store(head, std::memory_order_release);
    }
    if (dirty) {
      std::fflush(file_);
      dirty = false;
    }
    if (!keep_running) break;  // the ring was drained after the stop was seen
    std::this_thread::sleep_for(kWriterIdle);
  }
}

}  // namespace sonoservo::can
