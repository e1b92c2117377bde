// CiA 402 drive profile: the power state machine seen through the statusword (6041h), the
// controlword (6040h) that moves a drive one step toward a wanted state, modes of operation
// (6060h) and the homing bits. Pure: no OS headers, no allocation.
#pragma once

#include <cstdint>
#include <string_view>

namespace sonoservo::canopen {

/// Power state of a CiA 402 drive (statusword bits 0-3, 5, 6).
enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< a bit pattern the profile does not define
};

/// Decodes the power state with the standard masks 0x4F / 0x6F.
[[nodiscard]] DriveState decode_statusword(std::uint16_t statusword);
/// "switch-on disabled", "operation enabled", …
[[nodiscard]] std::string_view drive_state_name(DriveState s);

/// Where the master wants a drive's state machine to go.
enum class DriveTarget : std::uint8_t {
  kOperationEnabled,  ///< power the motor and follow setpoints
  kDisabled,          ///< disable voltage: switch-on disabled, motor unpowered
  kQuickStop,         ///< quick stop: decelerate on the drive's quick-stop ramp, then disable
};

/// Controlword commands (bits 0-3, 7).
namespace controlword {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;   ///< acts on its rising edge
inline constexpr std::uint16_t kHomingStart = 0x0010;  ///< bit 4 in homing mode
inline constexpr std::uint16_t kCommandMask = 0x008F;  ///< the state-machine bits
}  // namespace controlword

/// Statusword bits besides the state.
namespace statusword {
inline constexpr std::uint16_t kFault = 0x0008;
inline constexpr std::uint16_t kWarning = 0x0080;
inline constexpr std::uint16_t kRemote = 0x0200;
inline constexpr std::uint16_t kTargetReached = 0x0400;   ///< bit 10
inline constexpr std::uint16_t kHomingAttained = 0x1000;  ///< bit 12 in homing mode
inline constexpr std::uint16_t kHomingError = 0x2000;     ///< bit 13 in homing mode
}  // namespace statusword

/// The controlword (state bits only) that moves a drive in state `s` one step toward
/// `target`. In fault, toward operation enabled, it alternates 0x00 and 0x80 so that bit 7
/// rises: `previous` is the controlword sent last cycle. From quick stop active toward
/// operation enabled it disables voltage first (transition 12), then runs the normal sequence.
[[nodiscard]] std::uint16_t controlword_toward(DriveState s, DriveTarget target,
                                               std::uint16_t previous);

/// Modes of operation (6060h / 6061h).
enum class OpMode : std::int8_t {
  kHoming = 6,
  kCyclicPosition = 8,  ///< CSP
  kCyclicVelocity = 9,  ///< CSV
  kCyclicTorque = 10,   ///< CST
};

}  // namespace sonoservo::canopen
