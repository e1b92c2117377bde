// Real-time set-up of the controller process (OS shell): lock memory, pre-fault stack and heap,
// keep glibc from returning memory to the kernel, SCHED_FIFO and CPU affinity.
#pragma once

#include <string>
#include <vector>

namespace sonoservo::fw {

struct RtRequest {
  int priority = 0;  ///< SCHED_FIFO priority 1..99; 0 = do not change the scheduler
  int cpu = -1;      ///< pin the calling thread to this CPU; −1 = do not pin
  bool lock_memory = true;
  std::size_t stack_prefault_bytes = std::size_t{256} * 1024;
  std::size_t heap_prefault_bytes = std::size_t{8} * 1024 * 1024;
};

struct RtReport {
  bool memory_locked = false;
  bool scheduler_set = false;
  bool affinity_set = false;
  std::vector<std::string> warnings;  ///< one sentence per thing that could not be done
  /// True when every requested item took effect.
  [[nodiscard]] bool complete(const RtRequest& r) const;
};

/// Applies what `r` asks for; never fails hard: what cannot be done is reported in warnings.
RtReport apply_rt(const RtRequest& r);

/// Minor page faults of the calling thread so far (getrusage RUSAGE_THREAD).
long minor_faults_now();

}  // namespace sonoservo::fw
