// Register map of one Modbus position-mode drive (docs/buses.md), as holding registers of its
// unit id (the joint's bus_node_id), and the pure conversions around it: command and status
// blocks to and from registers, 32-bit values in either word order, counts to joint units, and
// the English text of Modbus exception codes. Pure: no OS or libmodbus headers.
//
// One I/O round per joint is one write of the command block (FC 16, registers 0..6) and one
// read of the status block (FC 3, registers 16..22).
//
//   reg  name             type     unit / bits
//   0    control          u16      bit 0 enable, 1 fault reset (rising edge), 2 quick stop, 3 home
//   1    mode             u16      1 position, 2 velocity, 3 torque
//   2-3  target position  i32      counts (motor encoder)
//   4-5  target velocity  i32      counts/s (position mode: feedforward)
//   6    target torque    i16      ‰ of rated torque (rated = the joint's effort_max)
//   16   status           u16      bit 0 ready, 1 enabled, 2 fault, 3 target reached, 4 homed,
//                                  5 moving
//   17   fault code       u16      drive specific, 0: none
//   18-19 actual position i32      counts
//   20-21 actual velocity i32      counts/s
//   22   actual torque    i16      ‰ of rated torque
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "board/board.hpp"

namespace sonoservo::fw::modbus {

/// Register addresses (0-based protocol addresses of holding registers).
namespace reg {
inline constexpr std::uint16_t kControl = 0;
inline constexpr std::uint16_t kMode = 1;
inline constexpr std::uint16_t kTargetPosition = 2;  ///< and 3
inline constexpr std::uint16_t kTargetVelocity = 4;  ///< and 5
inline constexpr std::uint16_t kTargetTorque = 6;
inline constexpr std::uint16_t kStatus = 16;
inline constexpr std::uint16_t kFaultCode = 17;
inline constexpr std::uint16_t kActualPosition = 18;  ///< and 19
inline constexpr std::uint16_t kActualVelocity = 20;  ///< and 21
inline constexpr std::uint16_t kActualTorque = 22;
}  // namespace reg

inline constexpr std::uint16_t kCommandStart = reg::kControl;
inline constexpr std::uint16_t kCommandCount = 7;  ///< registers 0..6
inline constexpr std::uint16_t kStatusStart = reg::kStatus;
inline constexpr std::uint16_t kStatusCount = 7;  ///< registers 16..22
/// Registers a drive holds: 0 .. kRegisterCount−1 (7..15 reserved, read as 0).
inline constexpr std::uint16_t kRegisterCount = kStatusStart + kStatusCount;

namespace control_bits {
inline constexpr std::uint16_t kEnable = 1U << 0;
inline constexpr std::uint16_t kFaultReset = 1U << 1;  ///< acts on the rising edge
inline constexpr std::uint16_t kQuickStop = 1U << 2;
inline constexpr std::uint16_t kHome = 1U << 3;
}  // namespace control_bits

namespace status_bits {
inline constexpr std::uint16_t kReady = 1U << 0;
inline constexpr std::uint16_t kEnabled = 1U << 1;
inline constexpr std::uint16_t kFault = 1U << 2;
inline constexpr std::uint16_t kTargetReached = 1U << 3;
inline constexpr std::uint16_t kHomed = 1U << 4;
inline constexpr std::uint16_t kMoving = 1U << 5;
}  // namespace status_bits

/// Register 1 values.
enum class ModeCode : std::uint16_t { kPosition = 1, kVelocity = 2, kTorque = 3 };
[[nodiscard]] ModeCode mode_code(DriveMode m);

using CommandRegisters = std::array<std::uint16_t, kCommandCount>;
using StatusRegisters = std::array<std::uint16_t, kStatusCount>;

/// The command block of one drive, in drive units.
struct DriveCommand {
  std::uint16_t control = 0;
  ModeCode mode = ModeCode::kPosition;
  std::int32_t target_position_counts = 0;
  std::int32_t target_velocity_counts_s = 0;
  std::int16_t target_torque_permille = 0;
  friend bool operator==(const DriveCommand&, const DriveCommand&) = default;
};

/// The status block of one drive, in drive units.
struct DriveStatus {
  std::uint16_t status = 0;
  std::uint16_t fault_code = 0;
  std::int32_t actual_position_counts = 0;
  std::int32_t actual_velocity_counts_s = 0;
  std::int16_t actual_torque_permille = 0;
  friend bool operator==(const DriveStatus&, const DriveStatus&) = default;
};

/// 32-bit value into two registers `out[0]`, `out[1]` (the lower address first) and back.
void encode_i32(std::int32_t v, WordOrder order, std::uint16_t* out);
[[nodiscard]] std::int32_t decode_i32(const std::uint16_t* in, WordOrder order);

[[nodiscard]] CommandRegisters encode_command(const DriveCommand& c, WordOrder order);
[[nodiscard]] DriveCommand decode_command(const CommandRegisters& r, WordOrder order);
[[nodiscard]] StatusRegisters encode_status(const DriveStatus& s, WordOrder order);
[[nodiscard]] DriveStatus decode_status(const StatusRegisters& r, WordOrder order);

/// Encoder counts per joint unit: counts_per_rev · gear_ratio / 2π [counts/ju].
[[nodiscard]] double counts_per_ju(const JointConfig& j);
/// Joint value [ju] (or [ju/s]) of a count value (or counts/s).
[[nodiscard]] double counts_to_ju(const JointConfig& j, double counts);
/// Nearest count value of a joint value [ju] (or [ju/s]), saturated to the int32 range.
[[nodiscard]] std::int32_t ju_to_counts(const JointConfig& j, double value_ju);
/// Effort [N·m] or [N] as ‰ of rated (effort_max), rounded and saturated to ±32767; and back.
[[nodiscard]] std::int16_t effort_to_permille(const JointConfig& j, double effort);
[[nodiscard]] double permille_to_effort(const JointConfig& j, std::int16_t permille);

/// English name of a Modbus exception code ("illegal data address"); "unknown exception" for
/// codes the standard does not define.
[[nodiscard]] std::string_view exception_message(std::uint8_t code);

}  // namespace sonoservo::fw::modbus
