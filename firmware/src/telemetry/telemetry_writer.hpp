// Telemetry and log files of sonoservo-ctl (OS shell). The real-time loop pushes CycleSamples and
// LogEvents into two fixed-capacity SPSC rings (allocation-free, lock-free, never blocking); one
// ordinary (SCHED_OTHER) thread polls the rings every few milliseconds with a plain sleep,
// formats the records and writes them to the files in batches. The two threads share nothing
// but the rings' atomic indices and a stop flag: no mutex, condition variable or futex.
//
// Life cycle, all from one (non-RT or not-yet-RT) thread except the two push functions:
//   TelemetryWriter w(cfg);     // allocates the rings (call before mlockall / the loop)
//   w.open(err);                // opens and truncates the files, writes the CSV header
//   w.start(err);               // starts the writer thread
//   … loop: w.push_sample(s); w.log(e);   // RT thread only (the single producer)
//   TelemetryStats st = w.stop();         // after the loop: drains, flushes, joins, closes
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include "telemetry/format.hpp"
#include "telemetry/records.hpp"
#include "telemetry/spsc_ring.hpp"

namespace sonoservo::telemetry {

struct TelemetryWriterConfig {
  std::string telemetry_path;  ///< CSV of samples; empty: no telemetry file
  std::string log_path;        ///< log lines; empty: no log file
  bool log_to_stderr = false;  ///< also write log lines of at least stderr_min to stderr
  Severity stderr_min = Severity::kInfo;
  CsvLayout layout;                         ///< CSV columns (joints and their units)
  std::size_t sample_capacity = 8192;       ///< sample ring [records], rounded up to a power of two
  std::size_t event_capacity = 1024;        ///< event ring [records], rounded up to a power of two
  std::int64_t poll_period_ns = 5'000'000;  ///< writer thread's sleep between polls [ns]
  std::size_t thread_stack_bytes = std::size_t{512} * 1024;  ///< writer thread stack [bytes]
  /// When ≥ 0: the writer thread's CPU affinity is every online CPU but this one (pass the loop's
  /// --cpu). When < 0 the thread keeps the affinity it inherits from the thread calling start().
  int avoid_cpu = -1;
};

/// Totals of one writer (any thread may read them; they settle after stop()).
struct TelemetryStats {
  std::uint64_t samples_written =
      0;  ///< taken from the ring and written (or, without a file, discarded)
  std::uint64_t events_written = 0;   ///< taken from the ring and written (or discarded)
  std::uint64_t samples_dropped = 0;  ///< push_sample found the ring full
  std::uint64_t events_dropped = 0;   ///< log found the ring full
  std::uint64_t write_errors = 0;     ///< failed writes (the file is then given up)
  std::string error;  ///< first write error, naming the file; empty if none (filled after stop())
};

/// One line for the operator, e.g. "telemetry: 1000 samples, 12 events written; 0 samples,
/// 0 events dropped (ring full)".
std::string summary(const TelemetryStats& s);

class TelemetryWriter {
 public:
  /// Allocates and zeroes both rings (sizes from `cfg`). Opens nothing yet.
  explicit TelemetryWriter(TelemetryWriterConfig cfg);
  /// Stops the thread (as stop()) and closes the files.
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// Opens (creates, truncates) the configured files and writes the CSV header. On failure
  /// `error` names the file and the errno text, and nothing stays open. Call once.
  bool open(std::string& error);
  /// Starts the writer thread (SCHED_OTHER, see the .cpp). Needs a successful open(). False with
  /// `error` when the thread cannot be created.
  bool start(std::string& error);
  /// Asks the thread to finish, waits for it (≤ one poll period plus the final drain), writes
  /// what is left in the rings, notes drops in the log file, closes the files. Idempotent; also
  /// works without start() (then it drains on the calling thread).
  TelemetryStats stop();

  /// RT side (one producer thread): copy a sample into the ring. False, counted, when full.
  /// No allocation, no lock, no system call.
  bool push_sample(const CycleSample& s) noexcept { return samples_.try_push(s); }
  /// RT side (one producer thread): copy an event into the ring. False, counted, when full.
  bool log(const LogEvent& e) noexcept { return events_.try_push(e); }
  /// RT side: copy a sentence into the note ring (written to the log file and, whatever the
  /// configuration, to stderr when its severity is warning or above). False when full.
  bool note(const TextNote& n) noexcept { return notes_.try_push(n); }

  [[nodiscard]] TelemetryStats stats() const;
  /// Scheduling policy the writer thread observed for itself (SCHED_OTHER …); −1 before start().
  [[nodiscard]] int thread_policy() const noexcept {
    return thread_policy_.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::size_t sample_capacity() const noexcept { return samples_.capacity(); }
  [[nodiscard]] std::size_t event_capacity() const noexcept { return events_.capacity(); }

 private:
  static void* thread_main(void* self);
  void run();
  /// Pops at most one ring's worth of each kind, writes it; true when anything was written.
  bool drain_once();
  void note_drops();
  void write_all(int& fd, const std::string& path, const std::string& text);
  void close_files();

  // The rings first (cache-line aligned; the only members the RT thread touches), then the rest
  // in the order that leaves no padding.
  SpscRing<CycleSample> samples_;
  SpscRing<LogEvent> events_;
  SpscRing<TextNote> notes_{64};
  pthread_t thread_{};
  // Written by the consumer only; read by anyone.
  std::atomic<std::uint64_t> samples_written_{0};
  std::atomic<std::uint64_t> events_written_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  // Consumer-only state (the writer thread, or the caller of stop() after the join).
  std::uint64_t noted_sample_drops_ = 0;
  std::uint64_t noted_event_drops_ = 0;
  std::string csv_buf_;
  std::string log_buf_;
  std::string err_buf_;
  std::string first_error_;  ///< read by others only after the thread has been joined
  TelemetryWriterConfig cfg_;
  int csv_fd_ = -1;
  int log_fd_ = -1;
  std::atomic<int> thread_policy_{-1};
  // Owner-thread state.
  bool opened_ = false;
  bool started_ = false;
  bool stopped_ = false;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace sonoservo::telemetry
