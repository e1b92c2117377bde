#include "canopen/cia402.hpp"

namespace sonoservo::canopen {

DriveState decode_statusword(std::uint16_t sw) {
  switch (sw & 0x4FU) {
    case 0x00:
      return DriveState::kNotReadyToSwitchOn;
    case 0x40:
      return DriveState::kSwitchOnDisabled;
    case 0x0F:
      return DriveState::kFaultReactionActive;
    case 0x08:
      return DriveState::kFault;
    default:
      break;
  }
  switch (sw & 0x6FU) {
    case 0x21:
      return DriveState::kReadyToSwitchOn;
    case 0x23:
      return DriveState::kSwitchedOn;
    case 0x27:
      return DriveState::kOperationEnabled;
    case 0x07:
      return DriveState::kQuickStopActive;
    default:
      break;
  }
  return DriveState::kUnknown;
}

std::string_view drive_state_name(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch-on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
    case DriveState::kUnknown:
      break;
  }
  return "unknown";
}

std::uint16_t controlword_toward(DriveState s, DriveTarget target, std::uint16_t previous) {
  using namespace controlword;
  switch (target) {
    case DriveTarget::kOperationEnabled:
      switch (s) {
        case DriveState::kSwitchOnDisabled:
          return kShutdown;
        case DriveState::kReadyToSwitchOn:
          return kSwitchOn;
        case DriveState::kSwitchedOn:
        case DriveState::kOperationEnabled:
          return kEnableOperation;
        case DriveState::kFault:
          // Rising edge of bit 7: low when it was high last cycle, high otherwise.
          return (previous & kFaultReset) != 0 ? kDisableVoltage : kFaultReset;
        case DriveState::kQuickStopActive:
        case DriveState::kNotReadyToSwitchOn:
        case DriveState::kFaultReactionActive:
        case DriveState::kUnknown:
          return kDisableVoltage;
      }
      break;
    case DriveTarget::kQuickStop:
      switch (s) {
        case DriveState::kOperationEnabled:
        case DriveState::kQuickStopActive:
        case DriveState::kReadyToSwitchOn:
        case DriveState::kSwitchedOn:
          return kQuickStop;
        default:
          return kDisableVoltage;
      }
    case DriveTarget::kDisabled:
      return kDisableVoltage;
  }
  return kDisableVoltage;
}

}  // namespace sonoservo::canopen
