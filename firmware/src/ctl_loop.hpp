// One control cycle of sonoservo-ctl, separated from the clock so tests and benchmarks can run
// the real cycle at any pace (OS shell: it owns the UDP link). Everything is allocated in the
// constructor and open(); cycle() does not allocate.
#pragma once

#include <cstdint>
#include <string>

#include "app/period_stats.hpp"
#include "app/point_controller.hpp"
#include "link/controller_link.hpp"

namespace sonoservo::fw {

struct CtlLoopConfig {
  std::int64_t period_ns = 1'000'000;
  double state_hz = 50.0;
  std::size_t max_frames_per_cycle = 32;
  protocol::EndpointConfig link;
  PointControllerConfig controller;
};

class CtlLoop {
 public:
  CtlLoop(const protocol::Key& key, const CtlLoopConfig& cfg, protocol::RandomSource rng = {});
  bool open(const protocol_io::Address& listen, std::string& error);
  /// One cycle at time `now_ns`; `overrun` when the wake-up missed its deadline.
  void cycle(std::int64_t now_ns, bool overrun);

  [[nodiscard]] ControllerLink& link() { return link_; }
  [[nodiscard]] const PointController& controller() const { return ctl_; }
  [[nodiscard]] const PeriodStats& stats() const { return stats_; }

 private:
  void handle_commands(std::int64_t now_ns);
  void handle_goal(std::int64_t now_ns);
  void report_faults(std::int64_t now_ns);

  CtlLoopConfig cfg_;
  ControllerLink link_;
  PointController ctl_;
  PeriodStats stats_;
  Inbox inbox_;
  std::int64_t state_every_ns_;
  std::int64_t prev_ns_ = 0;
  std::int64_t next_state_ns_ = 0;
  std::int64_t next_roll_ns_ = 0;
  std::uint32_t reported_faults_ = 0;
  bool started_ = false;
};

}  // namespace sonoservo::fw
