#include "sim_drives/io/serve_util.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <csignal>
#include <cstdio>
#include <fstream>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::host::sim_drives {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int /*sig*/) {
  g_stop = 1;
}

}  // namespace

std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool set_realtime(int priority, std::string& error) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) return true;
  error = "cannot set SCHED_FIFO priority " + std::to_string(priority) + " (" +
          protocol_io::errno_text(rc) + ")";
  return false;
}

void install_stop_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

bool stop_requested() {
  return g_stop != 0;
}

bool write_ready_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!(f << text << "\n")) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace sonoservo::host::sim_drives
