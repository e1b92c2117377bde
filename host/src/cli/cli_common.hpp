// Small helpers shared by the host subcommands (host/src/cli/).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace sonoservo::host {

/// Prints "error: OPTION: PROBLEM" on stderr and returns 2, the exit code of a bad option.
inline int option_error(const std::string& option, const std::string& problem) {
  std::fprintf(stderr, "error: %s: %s\n", option.c_str(), problem.c_str());
  return 2;
}

/// Monotonic time [ns] (detect::ClockFn for stage timings).
inline std::uint64_t steady_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace sonoservo::host
