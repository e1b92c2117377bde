// `sonoservo sim drives --protocol canopen`: the board's simulated CiA 402 drives behind a
// simulated CANable on a pty, driven in real time. One thread: poll on the pty master and the
// control socket with a timeout to the next plant step (1 kHz on CLOCK_MONOTONIC) or the next
// delayed output line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "board/board.hpp"
#include "sim_drives/fault_command.hpp"

namespace sonoservo::host::sim_drives {

struct CanopenServerOptions {
  std::string link_path;               ///< symlink to the pty slave ("" : none)
  std::string control_path;            ///< control socket ("" : none)
  std::string ready_file;              ///< written with the slave path once serving ("" : none)
  std::vector<ScheduledFault> faults;  ///< --fault options
  std::uint64_t seed = 1;              ///< corruption / truncation RNG
  double duration_s = 0.0;             ///< 0: until SIGINT/SIGTERM
  bool quiet = false;
};

/// What the run did (printed at exit unless quiet).
struct CanopenServerSummary {
  std::uint64_t frames_in = 0;   ///< frames the host sent to the bus
  std::uint64_t frames_out = 0;  ///< frame lines sent to the host
  std::uint64_t malformed = 0;   ///< host lines that did not decode (and overlong ones)
  std::uint64_t refused = 0;     ///< BEL replies
  std::uint64_t sdo_transfers = 0;
  std::uint64_t faults_injected = 0;  ///< --fault and control commands that changed something
  std::uint64_t corrupted = 0;
  std::uint64_t truncated = 0;
  std::uint64_t bytes_dropped = 0;  ///< host-bound bytes the pty would not take
};

/// Serves until duration, SIGINT or SIGTERM (install_stop_signals() first). Returns the exit
/// code: 0, or 1 when the pty or the control socket cannot be set up (message on stderr).
int run_canopen_server(const fw::Board& board, const CanopenServerOptions& opt,
                       CanopenServerSummary& summary);

}  // namespace sonoservo::host::sim_drives
