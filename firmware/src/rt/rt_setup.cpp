#include "rt/rt_setup.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::fw {
namespace {

// Touch a stack region so its pages exist (and, once locked, stay) before the loop runs.
[[gnu::noinline]] void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  std::array<unsigned char, kChunk> buf;
  volatile unsigned char* p = buf.data();
  for (std::size_t i = 0; i < kChunk; i += 64) p[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  p[0] = p[kChunk - 64];  // work after the call: no tail call, so each level keeps its frame
}

}  // namespace

bool RtReport::complete(const RtRequest& r) const {
  return (!r.lock_memory || memory_locked) && (r.priority == 0 || scheduler_set) &&
         (r.cpu < 0 || affinity_set);
}

RtReport apply_rt(const RtRequest& r) {
  RtReport rep;
  if (r.lock_memory) {
    // Keep freed memory in the process and serve large blocks from the heap, not fresh mmaps,
    // so a free after start-up cannot unmap locked pages and a later allocation fault them in.
    mallopt(M_TRIM_THRESHOLD, -1);  // NOLINT(concurrency-mt-unsafe): start-up, one thread
    mallopt(M_MMAP_MAX, 0);         // NOLINT(concurrency-mt-unsafe): start-up, one thread
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      rep.memory_locked = true;
    } else {
      rep.warnings.push_back("cannot lock memory (mlockall: " + protocol_io::errno_text(errno) +
                             "); raise LimitMEMLOCK / ulimit -l, running without locked memory");
    }
    prefault_stack(r.stack_prefault_bytes);
    if (r.heap_prefault_bytes > 0) {
      auto* p = static_cast<unsigned char*>(std::malloc(r.heap_prefault_bytes));
      if (p != nullptr) {
        for (std::size_t i = 0; i < r.heap_prefault_bytes; i += 4096) p[i] = 0;
        std::free(p);  // stays in the heap: trimming is off
      }
    }
  }
  if (r.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(r.cpu), &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc == 0) {
      rep.affinity_set = true;
    } else {
      rep.warnings.push_back("cannot pin to CPU " + std::to_string(r.cpu) + " (" +
                             protocol_io::errno_text(rc) + ")");
    }
  }
  if (r.priority > 0) {
    sched_param sp{};
    sp.sched_priority = r.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      rep.scheduler_set = true;
    } else {
      rep.warnings.push_back("cannot set SCHED_FIFO priority " + std::to_string(r.priority) + " (" +
                             protocol_io::errno_text(rc) +
                             "); grant LimitRTPRIO or CAP_SYS_NICE, running without real-time "
                             "scheduling");
    }
  }
  return rep;
}

long minor_faults_now() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

}  // namespace sonoservo::fw
