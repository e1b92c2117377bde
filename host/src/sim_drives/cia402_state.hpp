// The CiA 402 power state machine (device control, CiA 402-2 §6.2): states, the controlword
// commands that move between them and the statusword bits each state shows. Pure and stateless
// apart from the current state; the drive applies the consequences (power, motion).
// Deliberately independent of the master's firmware/src/canopen/cia402.hpp: the simulated drive
// is a second reading of the standard, so a misreading in one cannot hide behind shared code.
#pragma once

#include <cstdint>

namespace sonoservo::host::sim_drives {

enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

/// Statusword bits (6041h).
namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 1U << 0;
inline constexpr std::uint16_t kSwitchedOn = 1U << 1;
inline constexpr std::uint16_t kOperationEnabled = 1U << 2;
inline constexpr std::uint16_t kFault = 1U << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1U << 4;
inline constexpr std::uint16_t kQuickStop = 1U << 5;  ///< 0: a quick stop is active
inline constexpr std::uint16_t kSwitchOnDisabled = 1U << 6;
inline constexpr std::uint16_t kWarning = 1U << 7;
inline constexpr std::uint16_t kRemote = 1U << 9;
inline constexpr std::uint16_t kTargetReached = 1U << 10;
inline constexpr std::uint16_t kInternalLimit = 1U << 11;
inline constexpr std::uint16_t kOpMode12 = 1U << 12;  ///< homing attained; csp/csv/cst: following
inline constexpr std::uint16_t kOpMode13 = 1U << 13;  ///< homing error; csp: following error
}  // namespace sw

/// Controlword bits (6040h).
namespace cw {
inline constexpr std::uint16_t kSwitchOn = 1U << 0;
inline constexpr std::uint16_t kEnableVoltage = 1U << 1;
inline constexpr std::uint16_t kQuickStop = 1U << 2;  ///< 0: quick stop
inline constexpr std::uint16_t kEnableOperation = 1U << 3;
inline constexpr std::uint16_t kHomingStart = 1U << 4;  ///< homing mode: start on rising edge
inline constexpr std::uint16_t kFaultReset = 1U << 7;   ///< rising edge
inline constexpr std::uint16_t kHalt = 1U << 8;
}  // namespace cw

/// Commands a controlword encodes (bits 7, 3, 2, 1, 0).
enum class Cia402Command : std::uint8_t {
  kNone,  ///< no command (an undefined bit pattern)
  kShutdown,
  kSwitchOn,
  kEnableOperation,  ///< "switch on + enable operation" / "enable operation"
  kDisableVoltage,
  kQuickStop,
  kFaultReset,  ///< bit 7 set (the caller applies it on the rising edge only)
};

/// The command in `controlword`.
[[nodiscard]] Cia402Command decode_controlword(std::uint16_t controlword);

/// State after `cmd` from `s` (transitions 2–12, 15, 16). A fault reset moves Fault →
/// Switch on disabled only when `fault_cleared`. Fault entry (13, 14) is the drive's business.
[[nodiscard]] Cia402State next_state(Cia402State s, Cia402Command cmd, bool fault_cleared);

/// The state bits of the statusword (0–6, 9) for state `s`.
[[nodiscard]] std::uint16_t state_bits(Cia402State s);

/// State shown by a statusword (the master's decoding; tests use it too).
[[nodiscard]] Cia402State state_of_statusword(std::uint16_t statusword);

[[nodiscard]] const char* state_name(Cia402State s);

}  // namespace sonoservo::host::sim_drives
