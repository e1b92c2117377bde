#include "app/mode_machine.hpp"

#include <array>

namespace sonoservo::fw {
namespace {

using protocol::Mode;
using protocol::Reason;

constexpr Transition go(Mode m) {
  return {true, m, Reason::kNone};
}
constexpr Transition no(Reason r) {
  return {false, Mode::kOff, r};
}

constexpr Transition O = go(Mode::kOff);
constexpr Transition E = go(Mode::kEnabling);
constexpr Transition I = go(Mode::kIdle);
constexpr Transition H = go(Mode::kHoming);
constexpr Transition M = go(Mode::kMoving);
constexpr Transition F = go(Mode::kFollowing);
constexpr Transition D = go(Mode::kHolding);
constexpr Transition S = go(Mode::kStopping);
constexpr Transition X = go(Mode::kFault);
constexpr Transition ILL = no(Reason::kIllegalInState);
constexpr Transition BSY = no(Reason::kBusy);
constexpr Transition FLT = no(Reason::kFaultActive);
constexpr Transition UNK = no(Reason::kUnknownCommand);

using Row = std::array<Transition, kEventCount>;

// Columns: (unused), startup, shutdown, home, workspace-view, follow, stop, move-joint,
// move-cartesian, fault-reset, get-state, set-port | enabled, motion-done, stopped-hold,
// stopped-off, target-lost, target-back, fault-hold, fault-stop, fault-disable, stopped-fault.
// Rows in Mode order. Keep docs/controller.md in step (tests/firmware/test_mode_machine.cpp).
constexpr std::array<Row, kModeCount> kTable{{
    // off
    {UNK, E,   O,   ILL, ILL, ILL, ILL, ILL, ILL, O,  O, O,  //
     ILL, ILL, ILL, ILL, ILL, ILL, O,   O,   O,   ILL},
    // enabling
    {UNK, ILL, O,   BSY, BSY, BSY, E, BSY, BSY, E,  E, E,  //
     I,   ILL, ILL, ILL, ILL, ILL, X, X,   X,   ILL},
    // idle
    {UNK, ILL, S,   H,   M,   F,   I, M, M, I,  I, I,  //
     ILL, ILL, ILL, ILL, ILL, ILL, D, S, X, ILL},
    // homing
    {UNK, ILL, S,   H,   BSY, BSY, S, BSY, BSY, H,  H, H,  //
     ILL, I,   ILL, ILL, ILL, ILL, D, S,   X,   ILL},
    // moving
    {UNK, ILL, S,   H,   M,   F,   S, M, M, M,  M, M,  //
     ILL, I,   ILL, ILL, ILL, ILL, D, S, X, ILL},
    // following
    {UNK, ILL, S,   H,   M, F,   S, M, M, F,  F, F,  //
     ILL, ILL, ILL, ILL, D, ILL, D, S, X, ILL},
    // holding
    {UNK, ILL, S,   H,   M, F, D, M, M, D,  D, D,  //
     ILL, ILL, ILL, ILL, D, F, D, S, X, ILL},
    // stopping
    {UNK, ILL, S, BSY, BSY, BSY, S, BSY, BSY, S, S, S,  //
     ILL, ILL, D, O,   S,   ILL, S, S,   X,   X},
    // fault
    {UNK, FLT, O,   FLT, FLT, FLT, X, FLT, FLT, O,  X, X,  //
     ILL, ILL, ILL, ILL, ILL, ILL, X, X,   X,   ILL},
}};

}  // namespace

Transition transition(protocol::Mode from, Event e) {
  const auto m = static_cast<std::size_t>(from);
  const auto ev = static_cast<std::size_t>(e);
  if (m >= kModeCount || ev == 0 || ev >= kEventCount) return UNK;
  return kTable[m][ev];
}

const char* to_string(Event e) {
  switch (e) {
    case Event::kStartup:
      return "startup";
    case Event::kShutdown:
      return "shutdown";
    case Event::kHome:
      return "home";
    case Event::kWorkspaceView:
      return "workspace-view";
    case Event::kFollow:
      return "follow";
    case Event::kStop:
      return "stop";
    case Event::kMoveJoint:
      return "move-joint";
    case Event::kMoveCartesian:
      return "move-cartesian";
    case Event::kFaultReset:
      return "fault-reset";
    case Event::kGetState:
      return "get-state";
    case Event::kSetPort:
      return "set-port";
    case Event::kEnabled:
      return "enabled";
    case Event::kMotionDone:
      return "motion-done";
    case Event::kStoppedHold:
      return "stopped-hold";
    case Event::kStoppedOff:
      return "stopped-off";
    case Event::kTargetLost:
      return "target-lost";
    case Event::kTargetBack:
      return "target-back";
    case Event::kFaultHold:
      return "fault-hold";
    case Event::kFaultStop:
      return "fault-stop";
    case Event::kFaultDisable:
      return "fault-disable";
    case Event::kStoppedFault:
      return "stopped-fault";
  }
  return "unknown";
}

}  // namespace sonoservo::fw
