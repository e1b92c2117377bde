// Starting and stopping a child process (the controller, for the demo and tests).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace sonoservo::host {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Starts `argv[0]` with the given arguments. False with `error` set on failure.
  bool start(const std::vector<std::string>& argv, std::string& error);
  /// SIGTERM, then waits up to `timeout_ms` (SIGKILL after that). Returns the exit status or -1.
  int stop(int timeout_ms);
  /// True while the child runs.
  bool running();
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

/// Folder of the running executable (for finding sibling programs), "" if unknown.
std::string executable_dir();

}  // namespace sonoservo::host
