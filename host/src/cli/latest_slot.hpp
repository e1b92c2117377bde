// Latest-value handoff between two host threads (the servoing paper's asynchronous loops):
// the producer overwrites, the consumer takes the newest; values the consumer never took are
// counted as dropped (drop-oldest with a counter, capacity one). Host threads only: it uses a
// mutex, which is why it is not in the controller's real-time path.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <utility>

namespace sonoservo::host {

template <class T>
class LatestSlot {
 public:
  /// Stores v (swapped in: the caller gets the old buffer back to reuse).
  void put(T& v) {
    {
      std::lock_guard<std::mutex> lock(m_);
      std::swap(value_, v);
      if (full_) ++dropped_;
      full_ = true;
      ++produced_;
    }
    cv_.notify_one();
  }
  /// Takes the newest value into v (swapped), waiting at most `timeout`; false on timeout.
  bool take(T& v, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, timeout, [this] { return full_ || closed_; }) || !full_) return false;
    std::swap(value_, v);
    full_ = false;
    return true;
  }
  /// Wakes a waiting consumer for good (shutdown).
  void close() {
    {
      std::lock_guard<std::mutex> lock(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  [[nodiscard]] std::uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(m_);
    return dropped_;
  }
  [[nodiscard]] std::uint64_t produced() const {
    std::lock_guard<std::mutex> lock(m_);
    return produced_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  T value_{};
  bool full_ = false;
  bool closed_ = false;
  std::uint64_t dropped_ = 0;
  std::uint64_t produced_ = 0;
};

}  // namespace sonoservo::host
