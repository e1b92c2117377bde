// `sonoservo sim drives`: the board's joints as simulated drives in their own process, for the
// controller's bus tests. CANopen CiA 402 behind a simulated CANable on a pty (SLCAN), or
// Modbus TCP on loopback; fault injection from the command line (--fault) and a control socket.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sonoservo::host {

struct SimDrivesOptions {
  std::string board_path;                        ///< "" : the built-in sim3 board
  std::string protocol = "canopen";              ///< canopen | modbus
  std::string slcan_link;                        ///< canopen: symlink to the pty slave
  std::string modbus_listen = "127.0.0.1:1502";  ///< modbus: TCP host:port (port 0: any)
  std::string control_path;                      ///< UNIX control socket ("" : none)
  std::vector<std::string> faults;               ///< --fault KIND[:ARG…][@SECONDS]
  std::uint64_t seed = 0;                        ///< corruption RNG; 0: from the clock (printed)
  std::string ready_file;   ///< written once serving: pty slave path or TCP port
  double duration_s = 0.0;  ///< 0: until SIGINT/SIGTERM
  bool quiet = false;       ///< print nothing but errors
  int rt_priority = 0;      ///< SCHED_FIFO priority of the simulator; 0: not real-time
};

/// The board used when --board is not given.
std::string default_sim_drives_board();

/// Runs the simulator. Exit code: 0, 1 (cannot serve), 2 (bad options or board).
int run_sim_drives(const SimDrivesOptions& opt);

}  // namespace sonoservo::host
