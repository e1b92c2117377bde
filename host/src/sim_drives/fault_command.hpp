// Fault-injection commands of `sonoservo sim drives`, shared by the control socket (one command
// per line, "heartbeat-stop 2") and the --fault option ("heartbeat-stop:2@3.0": ':' separates
// the arguments, '@' the time [s] after start). Parsing and the CANopen side's effect; pure.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "sim_drives/drive_network.hpp"
#include "sim_drives/slcan_adapter.hpp"

namespace sonoservo::host::sim_drives {

enum class FaultKind : std::uint8_t {
  kHeartbeatStop,   ///< heartbeat-stop NODE: the node's heartbeat stops (all else works)
  kHeartbeatStart,  ///< heartbeat-start NODE
  kEmcy,            ///< emcy NODE CODE: one EMCY frame with CODE
  kSilent,          ///< silent NODE: the node sends nothing at all
  kAnswer,          ///< answer NODE: the node sends again
  kDriveFault,      ///< drive-fault NODE [CODE]: fault state + EMCY (default 0x2310)
  kCorrupt,         ///< corrupt P: each frame line to the host corrupted with probability P
  kTruncate,        ///< truncate P: each frame line cut short with probability P
  kDelay,           ///< delay MS: everything to the host (or every Modbus answer) MS later
  kException,       ///< exception NODE CODE (Modbus only): exception responses
  kDisconnect,      ///< disconnect (Modbus only): the server drops the connection once
  kClear,           ///< clear: every injected fault off
  kStatus,          ///< status: one line of state and counters
};

struct FaultCommand {
  FaultKind kind = FaultKind::kStatus;
  std::uint8_t node = 0;   ///< node id (CANopen) / unit id (Modbus)
  std::uint32_t code = 0;  ///< EMCY, drive fault or Modbus exception code
  double amount = 0.0;     ///< probability (corrupt, truncate) or delay [ms]
};

/// Parses one command ("emcy 2 0x2310"; numbers decimal or 0x hex). False with `error` set.
bool parse_fault_command(std::string_view line, FaultCommand& out, std::string& error);

/// A --fault option: the command and when it applies [s after start; 0 = at start].
struct ScheduledFault {
  FaultCommand command;
  double at_s = 0.0;
  bool done = false;
};

/// Parses "KIND[:ARG[:ARG]][@SECONDS]". False with `error` set.
bool parse_fault_spec(std::string_view spec, ScheduledFault& out, std::string& error);

/// Applies a command to the CANopen drives and adapter; returns the reply line ("ok …" or
/// "error: …", no newline). `now_ns` dates the EMCY frames of emcy and drive-fault.
std::string apply_fault(const FaultCommand& cmd, DriveNetwork& net, SlcanAdapter& adapter,
                        std::int64_t now_ns);

/// "ok open=… nodes=1:operational:enabled:hb,… frames_in=…": the status reply.
std::string status_line(DriveNetwork& net, const SlcanAdapter& adapter);

}  // namespace sonoservo::host::sim_drives
