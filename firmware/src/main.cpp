// sonoservo-ctl: the controller executable.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "ctl_app.hpp"

namespace {
int run(int argc, char** argv) {
  sonoservo::fw::CtlOptions opt;
  CLI::App app{
      "sonoservo-ctl: the real-time controller. Listens for authenticated sonoservo frames "
      "(GOAL, COMMAND, HEARTBEAT), runs the robot of --board at the board's period and reports "
      "STATE.\nJoints: the board's bus (simulated joints, CANopen CiA 402 drives over SLCAN, "
      "SocketCAN or gs_usb, or Modbus drives; docs/buses.md)."};
  opt.board_path = SONOSERVO_DEFAULT_BOARD;
  app.add_option("--board", opt.board_path, "robot description, boards/NAME.yaml")
      ->capture_default_str();
  app.add_option("--key", opt.key_path, "pre-shared key file (sonoservo keygen), mode 0600")
      ->required();
  app.add_option("--listen", opt.listen, "UDP address to listen on, host:port or [v6]:port")
      ->capture_default_str();
  double period_us = 0.0;
  app.add_option("--period-us", period_us, "control period [us] (default: the board's)")
      ->check(CLI::Range(100.0, 100000.0));
  app.add_option("--state-hz", opt.state_hz, "STATE telemetry rate [Hz]")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--duration", opt.duration_s,
                 "stop after this many seconds (0: run until signalled)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--port-file", opt.port_file, "write the bound UDP port to this file");
  app.add_flag("--quiet", opt.quiet, "print nothing but errors");
  app.add_option("--rt-priority", opt.rt_priority, "SCHED_FIFO priority (1-99; 0: not real-time)")
      ->check(CLI::Range(0, 99));
  app.add_option("--io-priority", opt.io_priority,
                 "SCHED_FIFO priority of the bus's I/O thread (Modbus; 0: not real-time; "
                 "default: one below --rt-priority)")
      ->check(CLI::Range(0, 99));
  app.add_option("--cpu", opt.cpu, "pin the control loop to this CPU")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--overrun-limit", opt.overrun_limit,
                 "consecutive deadline overruns that cause a controlled stop (default: the "
                 "board's)")
      ->check(CLI::Range(1, 100000));
  app.add_flag("--require-rt", opt.require_rt,
               "refuse to start unless memory locking and the requested priority/affinity work");
  app.add_option("--telemetry", opt.telemetry_path,
                 "write cycle samples (joints, tool, faults, timing) to this CSV file; a non-RT "
                 "thread writes it");
  app.add_option("--telemetry-hz", opt.telemetry_hz, "cycle samples per second in --telemetry")
      ->check(CLI::Range(0.001, 100000.0))
      ->capture_default_str();
  app.add_option("--log", opt.log_path,
                 "write events (sessions, commands, refusals, faults, overruns) to this file");
  app.add_option("--input", opt.inputs,
                 "a force or e-stop input, repeatable: netft:HOST[:PORT][,counts=N]..., "
                 "evdev:PATH,key=NAME..., modem:PATH[,line=cts|dsr|dcd|ri]... (docs/inputs.md)");
  app.add_option("--bus", opt.bus,
                 "joint bus: 'board' (the board file's), 'sim' (the in-process simulated joints, "
                 "for any board with simulation parameters), 'canopen' or 'modbus'")
      ->check(CLI::IsMember({"board", "sim", "canopen", "modbus"}))
      ->capture_default_str();
  app.add_option("--can", opt.can_spec,
                 "CAN adapter, overriding the board's canopen section: slcan:TTY[@BAUD], "
                 "socketcan:IFACE or gs_usb[:VID:PID][#SERIAL]");
  app.add_option("--can-log", opt.can_log,
                 "log every CAN frame to this file in candump -l format (canplayer replays it)");
  app.add_option("--modbus", opt.modbus,
                 "Modbus server, overriding the board's modbus section: HOST:PORT (TCP) or a tty "
                 "path (RTU)");
  app.add_option("--sim-truth", opt.sim_truth_path,
                 "simulated joints only: publish the plant's true joint positions and velocities "
                 "every cycle to this shared-memory file (best on a tmpfs, e.g. "
                 "/dev/shm/NAME), for `sonoservo sim world`; removed at exit (docs/controller.md)");
  // Like CLI11_PARSE, but every bad command line exits 2 (the project's "bad option" code;
  // CLI11's own codes are 100+), --help and --version 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  opt.period_ns = static_cast<std::int64_t>(period_us * 1000.0);
  return sonoservo::fw::run_controller(opt);
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
