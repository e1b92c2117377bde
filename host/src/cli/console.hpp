// `sonoservo console`: the following report's operator menu (§3.7.1) against a running
// controller: startup, shutdown, home, workspace view, follow, stop, get position, move to
// pose, set port, fault reset, accuracy test, status. Interactive on a terminal (any key stops a
// motion); scripted with --command or from a pipe on stdin (stops at the first refusal).
// Exit codes: 0 ok, 1 refused/failed/connection lost, 2 bad option. docs/console.md.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct ConsoleOptions {
  std::string key;                             ///< pre-shared key file (sonoservo keygen)
  std::string controller = "127.0.0.1:47800";  ///< controller HOST:PORT or [v6]:PORT
  std::vector<std::string> commands;           ///< --command, run in order, then exit
  double connect_timeout_s = 3.0;              ///< longest wait for the session [s]
  double motion_timeout_s = 30.0;              ///< longest home/view/move before STOP [s]
  bool no_menu = false;                        ///< interactive: do not print the menu first
};

/// Adds the `console` subcommand with its options to `app`.
CLI::App* add_console_command(CLI::App& app, ConsoleOptions& opt);
/// Runs the console; returns the exit code (0, 1 or 2).
int run_console(const ConsoleOptions& opt);

}  // namespace sonoservo::host
