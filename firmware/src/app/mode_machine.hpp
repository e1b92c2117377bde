// The controller's mode machine: which operator command is legal in which mode, and where each
// command and internal event leads. One table (mode_machine.cpp) is the single source of truth;
// docs/controller.md shows the same table and a test checks that the two agree.
// Pure logic: no time, no I/O.
#pragma once

#include <cstdint>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::fw {

/// Inputs of the mode machine: the operator commands (same numbering as protocol::CommandCode)
/// followed by internal events raised by the controller itself.
enum class Event : std::uint8_t {
  kStartup = 1,
  kShutdown = 2,
  kHome = 3,
  kWorkspaceView = 4,
  kFollow = 5,
  kStop = 6,
  kMoveJoint = 7,
  kMoveCartesian = 8,
  kFaultReset = 9,
  kGetState = 10,
  kSetPort = 11,
  // internal events
  kEnabled = 12,       ///< all drives report operation enabled
  kMotionDone = 13,    ///< homing or a point-to-point move reached its target
  kStoppedHold = 14,   ///< a controlled stop reached standstill; hold there
  kStoppedOff = 15,    ///< a controlled stop (shutdown) reached standstill; disable
  kTargetLost = 16,    ///< following, and the host flags the target invalid
  kTargetBack = 17,    ///< holding after kTargetLost, and a valid target arrives
  kFaultHold = 18,     ///< a fault whose reaction is hold
  kFaultStop = 19,     ///< a fault whose reaction is a controlled stop, then disable
  kFaultDisable = 20,  ///< a fault whose reaction is to disable at once
  kStoppedFault = 21,  ///< the controlled stop of a kFaultStop reached standstill
};
inline constexpr std::uint8_t kEventCount = 22;  ///< one past the largest value
inline constexpr std::uint8_t kModeCount = 9;

/// Outcome of an event in a mode.
struct Transition {
  bool allowed = false;                                ///< false: refused, nothing changes
  protocol::Mode next = protocol::Mode::kOff;          ///< mode after the event (if allowed)
  protocol::Reason refusal = protocol::Reason::kNone;  ///< NACK reason (if refused)
};

/// The table lookup. Events outside the table are refused with kUnknownCommand.
Transition transition(protocol::Mode from, Event e);

/// The event for an operator command.
constexpr Event event_of(protocol::CommandCode c) {
  return static_cast<Event>(c);
}

/// Name of an event for logs and the docs check ("startup", "enabled", …).
const char* to_string(Event e);

}  // namespace sonoservo::fw
