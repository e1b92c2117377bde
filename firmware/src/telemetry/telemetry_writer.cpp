#include "telemetry/telemetry_writer.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <utility>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::telemetry {

namespace {

int open_for_writing(const std::string& path, const char* what, std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = std::string("cannot open ") + what + " file '" + path +
            "': " + protocol_io::errno_text(errno);
  }
  return fd;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// Writes all of `text` to `fd`; false with errno set on failure.
bool write_fully(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

// Restricts the calling thread to every online CPU except `cpu`; nothing when that leaves none.
void avoid_cpu(int cpu) {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu < 0 || n < 2 || n > CPU_SETSIZE) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int i = 0; i < static_cast<int>(n); ++i) {
    if (i != cpu) CPU_SET(static_cast<std::size_t>(i), &set);
  }
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

}  // namespace

std::string summary(const TelemetryStats& s) {
  std::string out = "telemetry: " + std::to_string(s.samples_written) + " samples, " +
                    std::to_string(s.events_written) + " events written; " +
                    std::to_string(s.samples_dropped) + " samples, " +
                    std::to_string(s.events_dropped) + " events dropped (ring full)";
  if (!s.error.empty()) out += "; " + s.error;
  return out;
}

TelemetryWriter::TelemetryWriter(TelemetryWriterConfig cfg)
    : samples_(cfg.sample_capacity), events_(cfg.event_capacity), cfg_(std::move(cfg)) {
  csv_buf_.reserve(std::size_t{256} * 1024);
  log_buf_.reserve(std::size_t{16} * 1024);
}

TelemetryWriter::~TelemetryWriter() {
  stop();
  close_files();
}

bool TelemetryWriter::open(std::string& error) {
  if (opened_) return true;
  if (!cfg_.telemetry_path.empty()) {
    csv_fd_ = open_for_writing(cfg_.telemetry_path, "telemetry", error);
    if (csv_fd_ < 0) return false;
    std::string header;
    append_csv_header(cfg_.layout, header);
    if (!write_fully(csv_fd_, header)) {
      error = "cannot write telemetry file '" + cfg_.telemetry_path +
              "': " + protocol_io::errno_text(errno);
      close_files();
      return false;
    }
  }
  if (!cfg_.log_path.empty()) {
    log_fd_ = open_for_writing(cfg_.log_path, "log", error);
    if (log_fd_ < 0) {
      close_files();
      return false;
    }
  }
  opened_ = true;
  return true;
}

bool TelemetryWriter::start(std::string& error) {
  if (!opened_) {
    error = "telemetry writer: start() before a successful open()";
    return false;
  }
  if (started_) return true;
  if (stopped_) {
    error = "telemetry writer: start() after stop()";
    return false;
  }
  // The writer must never be real-time, even in a SCHED_FIFO process: a thread created by a
  // SCHED_FIFO thread inherits its policy and priority (glibc's default PTHREAD_INHERIT_SCHED),
  // and a FIFO writer at the loop's priority doing formatting and file I/O (which may block in the
  // kernel for milliseconds on page-cache writeback or journal commits) would delay the loop on
  // its CPU and could starve the rest of the system. So: explicit SCHED_OTHER, priority 0. The
  // loop, being SCHED_FIFO, then always preempts the writer. run() checks and re-applies it.
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_attr_setschedparam(&attr, &sp);
  // A small stack: with mlockall(MCL_FUTURE) every byte of it is locked.
  if (cfg_.thread_stack_bytes > 0) pthread_attr_setstacksize(&attr, cfg_.thread_stack_bytes);
  // Block every signal in the new thread (it inherits the creator's mask), so SIGINT/SIGTERM go
  // to the loop's thread, where the handlers' flag is read.
  sigset_t all;
  sigset_t old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  const int rc = pthread_create(&thread_, &attr, &TelemetryWriter::thread_main, this);
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    error = "cannot start the telemetry writer thread: " + protocol_io::errno_text(rc);
    return false;
  }
  started_ = true;
  return true;
}

void* TelemetryWriter::thread_main(void* self) {
  static_cast<TelemetryWriter*>(self)->run();
  return nullptr;
}

void TelemetryWriter::run() {
  pthread_setname_np(pthread_self(), "sonoservo-tlm");
  int policy = -1;
  sched_param sp{};
  if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0 && policy != SCHED_OTHER) {
    sp.sched_priority = 0;  // lowering the policy needs no privilege
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    pthread_getschedparam(pthread_self(), &policy, &sp);
  }
  thread_policy_.store(policy, std::memory_order_release);
  avoid_cpu(cfg_.avoid_cpu);
  const std::int64_t period = cfg_.poll_period_ns > 0 ? cfg_.poll_period_ns : 5'000'000;
  const timespec nap{static_cast<time_t>(period / 1'000'000'000),
                     static_cast<long>(period % 1'000'000'000)};
  while (!stop_requested_.load(std::memory_order_acquire)) {
    drain_once();
    note_drops();
    nanosleep(&nap, nullptr);  // a plain sleep: nothing the producer could be made to wait on
  }
}

bool TelemetryWriter::drain_once() {
  csv_buf_.clear();
  log_buf_.clear();
  err_buf_.clear();
  std::uint64_t n_samples = 0;
  std::uint64_t n_events = 0;
  CycleSample s;
  for (std::size_t i = 0; i < samples_.capacity() && samples_.try_pop(s); ++i) {
    if (csv_fd_ >= 0) append_csv_row(s, cfg_.layout, csv_buf_);
    ++n_samples;
  }
  LogEvent e;
  for (std::size_t i = 0; i < events_.capacity() && events_.try_pop(e); ++i) {
    const std::size_t at = log_buf_.size();
    append_event_line(e, log_buf_);
    if (cfg_.log_to_stderr && e.severity >= cfg_.stderr_min) err_buf_.append(log_buf_, at);
    ++n_events;
  }
  TextNote note;
  for (std::size_t i = 0; i < notes_.capacity() && notes_.try_pop(note); ++i) {
    const std::size_t at = log_buf_.size();
    append_time_s(note.time_ns, log_buf_);
    log_buf_ += ' ';
    log_buf_ += to_string(note.severity);
    log_buf_ += " note ";
    log_buf_.append(note.text.data(), std::min<std::size_t>(note.size, note.text.size()));
    log_buf_ += '\n';
    if (note.severity >= Severity::kWarning) err_buf_.append(log_buf_, at);
    ++n_events;
  }
  if (!csv_buf_.empty()) write_all(csv_fd_, cfg_.telemetry_path, csv_buf_);
  if (!log_buf_.empty()) write_all(log_fd_, cfg_.log_path, log_buf_);
  if (!err_buf_.empty()) {
    std::fwrite(err_buf_.data(), 1, err_buf_.size(), stderr);
    std::fflush(stderr);
  }
  // "Written" counts records taken from the ring and handed to the files (or discarded because
  // no file was configured).
  samples_written_.store(samples_written_.load(std::memory_order_relaxed) + n_samples,
                         std::memory_order_relaxed);
  events_written_.store(events_written_.load(std::memory_order_relaxed) + n_events,
                        std::memory_order_relaxed);
  return n_samples + n_events > 0;
}

void TelemetryWriter::note_drops() {
  const std::uint64_t ds = samples_.dropped();
  const std::uint64_t de = events_.dropped();
  if (ds == noted_sample_drops_ && de == noted_event_drops_) return;
  std::string line;
  append_time_s(monotonic_ns(), line);
  line += " warning ring-full samples_dropped=" + std::to_string(ds - noted_sample_drops_) +
          " events_dropped=" + std::to_string(de - noted_event_drops_) + "\n";
  noted_sample_drops_ = ds;
  noted_event_drops_ = de;
  write_all(log_fd_, cfg_.log_path, line);
  if (cfg_.log_to_stderr && Severity::kWarning >= cfg_.stderr_min) {
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
  }
}

void TelemetryWriter::write_all(int& fd, const std::string& path, const std::string& text) {
  if (fd < 0) return;
  if (write_fully(fd, text)) return;
  write_errors_.store(write_errors_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (first_error_.empty())
    first_error_ = "cannot write '" + path + "': " + protocol_io::errno_text(errno);
  ::close(fd);  // give the file up rather than fail on every batch
  fd = -1;
}

TelemetryStats TelemetryWriter::stop() {
  if (!stopped_) {
    stopped_ = true;
    if (started_) {
      stop_requested_.store(true, std::memory_order_release);
      pthread_join(thread_, nullptr);
    }
    // Final drain on this thread (the producer has stopped): bounded, since nothing refills.
    for (int i = 0; i < 4 && drain_once(); ++i) {
    }
    note_drops();
    close_files();
  }
  return stats();
}

TelemetryStats TelemetryWriter::stats() const {
  TelemetryStats s;
  s.samples_written = samples_written_.load(std::memory_order_relaxed);
  s.events_written = events_written_.load(std::memory_order_relaxed);
  s.samples_dropped = samples_.dropped();
  s.events_dropped = events_.dropped();
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  if (stopped_) s.error = first_error_;
  return s;
}

void TelemetryWriter::close_files() {
  if (csv_fd_ >= 0) ::close(csv_fd_);
  if (log_fd_ >= 0) ::close(log_fd_);
  csv_fd_ = -1;
  log_fd_ = -1;
}

}  // namespace sonoservo::telemetry
