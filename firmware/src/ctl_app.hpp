// sonoservo-ctl's run loop (OS shell): socket, clock, signals, and the pure controller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sonoservo::fw {

struct CtlOptions {
  std::string key_path;
  std::string board_path;  ///< boards/NAME.yaml
  std::string listen = "127.0.0.1:47800";
  std::int64_t period_ns = 0;  ///< control period [ns]; 0: the board's
  double state_hz = 50.0;      ///< STATE telemetry rate [Hz]
  double duration_s = 0.0;     ///< stop after this long, 0 = until SIGINT/SIGTERM
  std::string port_file;       ///< write the bound UDP port here once listening
  bool quiet = false;
  int rt_priority = 0;          ///< SCHED_FIFO priority, 0 = leave the scheduler alone
  int io_priority = -1;         ///< SCHED_FIFO priority of bus I/O threads; −1: rt_priority − 1
  int cpu = -1;                 ///< pin the loop to this CPU, −1 = no pinning
  int overrun_limit = 0;        ///< consecutive overruns → controlled stop; 0: the board's
  bool require_rt = false;      ///< refuse to start when the real-time set-up is incomplete
  std::string telemetry_path;   ///< CSV of cycle samples (written by a non-RT thread); empty: none
  double telemetry_hz = 100.0;  ///< cycle samples per second in the CSV [Hz]
  std::string log_path;         ///< event log file (written by a non-RT thread); empty: none
  std::vector<std::string> inputs;  ///< force / e-stop source specs (docs/inputs.md)
  std::string bus = "board";        ///< joint bus: "board" (the board's), sim, canopen, modbus
  std::string can_spec;             ///< --can: CAN adapter, overrides the board's canopen section
  std::string can_log;              ///< --can-log: candump -l log of every CAN frame
  std::string modbus;               ///< --modbus: HOST:PORT or tty, overrides the board's
  std::string sim_truth_path;       ///< --sim-truth: shared-memory file of the plant's truth
};

/// Runs the controller until signalled or `duration_s` passes. Returns a process exit code.
int run_controller(const CtlOptions& opt);

}  // namespace sonoservo::fw
