// One control cycle of sonoservo-ctl, separated from the clock so tests and benchmarks can run
// the real cycle at any pace (OS shell: it owns the UDP link). Everything is allocated in the
// constructor and open(); cycle() does not allocate.
#pragma once

#include <cstdint>
#include <string>

#include <memory>

#include "app/period_stats.hpp"
#include "board/board.hpp"
#include "bus/bus_stack.hpp"
#include "bus/sim_bus.hpp"
#include "control/joint_controller.hpp"
#include "inputs/io/input_set.hpp"
#include "kinematics/factory.hpp"
#include "link/controller_link.hpp"
#include "sonoservo/protocol_io/sim_truth.hpp"
#include "telemetry/decimator.hpp"
#include "telemetry/telemetry_writer.hpp"

namespace sonoservo::fw {

struct CtlLoopConfig {
  double state_hz = 50.0;
  std::size_t max_frames_per_cycle = 32;  ///< session-socket datagrams read per cycle
  protocol::EndpointConfig link;
  LinkOptions link_options;
  BusOptions bus;  ///< overrides of the board's bus section (--can, --can-log, --modbus)
};

class CtlLoop {
 public:
  /// Builds the kinematics and the joint bus of `board` (CANopen: configures the drives).
  /// Check ok() afterwards.
  CtlLoop(const protocol::Key& key, const Board& board, const CtlLoopConfig& cfg,
          protocol::RandomSource rng = {});
  /// False when the board's kinematics or bus could not be built (see error()).
  [[nodiscard]] bool ok() const { return controller_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }
  bool open(const protocol_io::Address& listen, std::string& error);
  /// One cycle at time `now_ns`; `overrun` when the wake-up missed its deadline;
  /// `wake_latency_ns`: wake-up time − deadline (for telemetry).
  void cycle(std::int64_t now_ns, bool overrun, std::int64_t wake_latency_ns = 0);
  /// Sends log events and (at `sample_hz`) cycle samples to `writer`, which must outlive the
  /// loop. Pushing only copies into the writer's rings: no allocation, no lock, no system call.
  void attach_telemetry(telemetry::TelemetryWriter& writer, double sample_hz);
  /// Start-up (allocates, system calls): publishes the simulated plant's true joint state to the
  /// shared-memory file `path` every cycle from now on (protocol_io/sim_truth.hpp), for a
  /// simulator in another process. False with a sentence when the bus is not the simulated one
  /// or the file cannot be created. Publishing in the cycle is wait-free, no allocation, no
  /// system call.
  bool open_sim_truth(const std::string& path, std::string& error);
  [[nodiscard]] const protocol_io::SimTruthWriter& sim_truth() const { return truth_; }

  /// The force and e-stop sources; add them (InputSet::add) before the first cycle.
  [[nodiscard]] inputs::InputSet& inputs() { return inputs_; }
  [[nodiscard]] ControllerLink& link() { return link_; }
  [[nodiscard]] const JointController& controller() const { return *controller_; }
  [[nodiscard]] SimBus* sim_bus() { return bus_stack_.sim(); }
  [[nodiscard]] JointBus& bus() { return bus_stack_.bus(); }
  /// "simulated joints", "CANopen on slcan:… (3 drives)", …
  [[nodiscard]] const std::string& bus_description() const { return bus_stack_.description(); }
  [[nodiscard]] const std::string& bus_warnings() const { return bus_stack_.warnings(); }
  /// The bus's I/O thread was given a priority it could not get (see bus_warnings()).
  [[nodiscard]] bool bus_io_priority_refused() const { return bus_stack_.io_priority_refused(); }
  [[nodiscard]] std::string bus_summary() const { return bus_stack_.summary(); }
  /// After the last cycle: drives off and left safe (BusStack::shutdown).
  void shutdown_bus() { bus_stack_.shutdown(board_.period_ns); }
  [[nodiscard]] const PeriodStats& stats() const { return stats_; }

 private:
  void handle_commands(std::int64_t now_ns);
  void handle_goal(std::int64_t now_ns);
  void report_faults(std::int64_t now_ns);
  static bool is_bus_fault(protocol::FaultCode c);
  /// The bus's fault sentence to the telemetry writer's notes (stderr and the log).
  void note_bus_fault(std::int64_t now_ns);
  void log(const telemetry::LogEvent& e) {
    if (tel_ != nullptr) tel_->log(e);
  }
  void emit_sample(std::int64_t now_ns, bool overrun, std::int64_t wake_latency_ns);
  ExternalInputs poll_inputs(std::int64_t now_ns);
  void publish_truth(std::int64_t now_ns);

  // Ordered to keep padding small (clang-analyzer's optimal order); no member's initialiser
  // reads another member.
  ControllerLink link_;
  Board board_;
  BusStack bus_stack_;  // built at start-up
  std::unique_ptr<JointController> controller_;
  std::int64_t inputs_grace_until_ns_ = 0;  ///< a force source may stay silent until then
  std::int64_t state_every_ns_;
  std::int64_t prev_ns_ = 0;
  std::int64_t next_state_ns_ = 0;
  std::int64_t next_roll_ns_ = 0;
  telemetry::TelemetryWriter* tel_ = nullptr;
  std::uint64_t cycle_index_ = 0;
  std::uint64_t total_overruns_ = 0;
  std::int64_t next_counters_ns_ = 0;
  std::string error_;
  CtlLoopConfig cfg_;
  inputs::InputSet inputs_;
  Inbox inbox_;
  KinematicsStorage kin_storage_;
  PeriodStats stats_;
  std::uint32_t reported_faults_ = 0;
  std::uint32_t consecutive_overruns_ = 0;
  telemetry::Decimator decimator_{0.0, 1};
  protocol_io::SimTruthWriter truth_;
  bool started_ = false;
};

}  // namespace sonoservo::fw
