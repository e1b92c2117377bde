// Small OS helpers of the simulator's serving loops: the monotonic clock, SIGINT/SIGTERM as a
// stop flag, and the ready file written atomically once the simulator serves.
#pragma once

#include <cstdint>
#include <string>

namespace sonoservo::host::sim_drives {

/// CLOCK_MONOTONIC [ns].
std::int64_t mono_ns();

/// Installs SIGINT and SIGTERM handlers that set the stop flag.
void install_stop_signals();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();

/// Puts the calling thread (and the threads it creates afterwards) on SCHED_FIFO at
/// `priority` (1..99): simulated drives stand in for hardware with processors of its own, which
/// a busy host computer cannot delay. False with the reason in `error`.
bool set_realtime(int priority, std::string& error);

/// Writes `text` + "\n" to `path` through a temporary file and rename (readers never see a
/// partial file). False on failure.
bool write_ready_file(const std::string& path, const std::string& text);

}  // namespace sonoservo::host::sim_drives
