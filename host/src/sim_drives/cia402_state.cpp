#include "sim_drives/cia402_state.hpp"

namespace sonoservo::host::sim_drives {

Cia402Command decode_controlword(std::uint16_t c) {
  if ((c & cw::kFaultReset) != 0) return Cia402Command::kFaultReset;
  if ((c & 0x02U) == 0) return Cia402Command::kDisableVoltage;       // xxxx xx0x
  if ((c & 0x06U) == 0x02U) return Cia402Command::kQuickStop;        // xxxx x01x
  if ((c & 0x07U) == 0x06U) return Cia402Command::kShutdown;         // xxxx x110
  if ((c & 0x0FU) == 0x07U) return Cia402Command::kSwitchOn;         // xxxx 0111
  if ((c & 0x0FU) == 0x0FU) return Cia402Command::kEnableOperation;  // xxxx 1111
  return Cia402Command::kNone;
}

Cia402State next_state(Cia402State s, Cia402Command cmd, bool fault_cleared) {
  using S = Cia402State;
  using C = Cia402Command;
  switch (s) {
    case S::kNotReadyToSwitchOn:
      return S::kSwitchOnDisabled;  // transition 1: self-test done
    case S::kSwitchOnDisabled:
      return cmd == C::kShutdown ? S::kReadyToSwitchOn : s;  // 2
    case S::kReadyToSwitchOn:
      if (cmd == C::kSwitchOn) return S::kSwitchedOn;                                      // 3
      if (cmd == C::kEnableOperation) return S::kOperationEnabled;                         // 3 + 4
      if (cmd == C::kDisableVoltage || cmd == C::kQuickStop) return S::kSwitchOnDisabled;  // 7
      return s;
    case S::kSwitchedOn:
      if (cmd == C::kEnableOperation) return S::kOperationEnabled;                         // 4
      if (cmd == C::kShutdown) return S::kReadyToSwitchOn;                                 // 6
      if (cmd == C::kDisableVoltage || cmd == C::kQuickStop) return S::kSwitchOnDisabled;  // 10
      return s;
    case S::kOperationEnabled:
      if (cmd == C::kSwitchOn) return S::kSwitchedOn;              // 5
      if (cmd == C::kShutdown) return S::kReadyToSwitchOn;         // 8
      if (cmd == C::kDisableVoltage) return S::kSwitchOnDisabled;  // 9
      if (cmd == C::kQuickStop) return S::kQuickStopActive;        // 11
      return s;
    case S::kQuickStopActive:
      if (cmd == C::kDisableVoltage) return S::kSwitchOnDisabled;   // 12
      if (cmd == C::kEnableOperation) return S::kOperationEnabled;  // 16
      return s;
    case S::kFaultReactionActive:
      return s;  // 14 happens when the reaction completes (the drive's business)
    case S::kFault:
      return cmd == C::kFaultReset && fault_cleared ? S::kSwitchOnDisabled : s;  // 15
  }
  return s;
}

std::uint16_t state_bits(Cia402State s) {
  using S = Cia402State;
  constexpr std::uint16_t kOn = sw::kVoltageEnabled | sw::kQuickStop | sw::kRemote;
  switch (s) {
    case S::kNotReadyToSwitchOn:
      return sw::kRemote;
    case S::kSwitchOnDisabled:
      return sw::kSwitchOnDisabled | sw::kRemote;
    case S::kReadyToSwitchOn:
      return sw::kReadyToSwitchOn | kOn;
    case S::kSwitchedOn:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | kOn;
    case S::kOperationEnabled:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | kOn;
    case S::kQuickStopActive:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kVoltageEnabled |
             sw::kRemote;
    case S::kFaultReactionActive:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kFault |
             sw::kVoltageEnabled | sw::kRemote;
    case S::kFault:
      return sw::kFault | sw::kRemote;
  }
  return 0;
}

Cia402State state_of_statusword(std::uint16_t s) {
  using S = Cia402State;
  if ((s & 0x4FU) == 0x00U) return S::kNotReadyToSwitchOn;
  if ((s & 0x4FU) == 0x40U) return S::kSwitchOnDisabled;
  if ((s & 0x6FU) == 0x21U) return S::kReadyToSwitchOn;
  if ((s & 0x6FU) == 0x23U) return S::kSwitchedOn;
  if ((s & 0x6FU) == 0x27U) return S::kOperationEnabled;
  if ((s & 0x6FU) == 0x07U) return S::kQuickStopActive;
  if ((s & 0x4FU) == 0x0FU) return S::kFaultReactionActive;
  if ((s & 0x4FU) == 0x08U) return S::kFault;
  return S::kNotReadyToSwitchOn;
}

const char* state_name(Cia402State s) {
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn:
      return "not-ready";
    case Cia402State::kSwitchOnDisabled:
      return "switch-on-disabled";
    case Cia402State::kReadyToSwitchOn:
      return "ready";
    case Cia402State::kSwitchedOn:
      return "switched-on";
    case Cia402State::kOperationEnabled:
      return "enabled";
    case Cia402State::kQuickStopActive:
      return "quick-stop";
    case Cia402State::kFaultReactionActive:
      return "fault-reaction";
    case Cia402State::kFault:
      return "fault";
  }
  return "?";
}

}  // namespace sonoservo::host::sim_drives
