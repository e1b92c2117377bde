// The start-up SDO sequence for each drive, built from the board file: producer heartbeat,
// the PDO mappings (RPDO1 setpoints, TPDO1/TPDO2 feedback), the initial mode of operation, the
// interpolation period and the homing method. Fixed capacity, pure; docs/buses.md lists it.
//
// RPDO1 (0x200 + node, synchronous): controlword 6040h u16 | target i32 (607Ah CSP, 60FFh CSV)
//   or i16 (6071h CST) | modes of operation 6060h i8.                     7 or 5 bytes
// TPDO1 (0x180 + node, every SYNC): statusword 6041h u16 | position actual 6064h i32 |
//   modes display 6061h i8.                                                7 bytes
// TPDO2 (0x280 + node, every SYNC): velocity actual 606Ch i32 | torque actual 6077h i16. 6 bytes
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "board/board.hpp"
#include "canopen/cia402.hpp"

namespace sonoservo::canopen {

/// Bus-load options the board file does not carry (yet); docs/buses.md gives the bus load.
struct CanopenOptions {
  /// SYNC and RPDOs every `sync_divider` control cycles (1 … 240); the drives interpolate over
  /// sync_divider · period (60C2h, 1006h). 1: every cycle.
  std::uint8_t sync_divider = 1;
  /// TPDO2 (velocity and torque actual) every `tpdo2_every` SYNCs (its transmission type,
  /// 1 … 240). 1: every SYNC.
  std::uint8_t tpdo2_every = 1;
};

/// One expedited SDO write of the start-up sequence.
struct SdoWrite {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  ///< little-endian, the low `size` bytes are sent
  std::uint8_t size = 0;    ///< [bytes] 1, 2 or 4
  /// A refusal is tolerated (the object is optional: disabling unused PDOs, 1006h).
  bool optional = false;
  friend bool operator==(const SdoWrite&, const SdoWrite&) = default;
};

inline constexpr std::size_t kMaxConfigWrites = 48;

/// The writes for one drive, in order.
struct DriveConfigPlan {
  std::array<SdoWrite, kMaxConfigWrites> writes{};
  std::size_t count = 0;
  void add(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
           bool optional = false);
};

/// Mode of operation for a drive mode (CSP, CSV, CST).
[[nodiscard]] OpMode op_mode_of(fw::DriveMode mode);
/// Mapping entry (index << 16 | sub << 8 | bits) of the RPDO1 target for a drive mode.
[[nodiscard]] std::uint32_t target_mapping_of(fw::DriveMode mode);
/// Bytes of RPDO1 for a drive mode (7 for position/velocity, 5 for torque).
[[nodiscard]] std::uint8_t rpdo1_length(fw::DriveMode mode);
inline constexpr std::uint8_t kTpdo1Length = 7;
inline constexpr std::uint8_t kTpdo2Length = 6;

/// 60C2h: the period as mantissa · 10^exponent s (e.g. 1 ms → 1, −3); false when no mantissa
/// of 1 … 255 with exponent −128 … 0 represents it exactly.
bool interpolation_period(std::int64_t period_ns, std::uint8_t& mantissa, std::int8_t& exponent);

/// A divider or rate clamped to 1 … 240.
[[nodiscard]] std::uint8_t clamp_every(std::uint8_t v);

/// The SDO writes that configure joint `joint` of `board` (bus_node_id, drive_mode).
[[nodiscard]] DriveConfigPlan build_drive_config(const fw::Board& board, std::size_t joint,
                                                 const CanopenOptions& options = {});

/// Bus load of the cyclic traffic at worst-case bit stuffing (can::wire_bits_worst).
struct BusLoad {
  unsigned frames_per_sync = 0;  ///< RPDOs, SYNC, TPDO1s (TPDO2s when every SYNC)
  double bits_per_sync = 0.0;    ///< incl. TPDO2s and heartbeats averaged over their period
  double capacity_bits = 0.0;    ///< bit times in one SYNC period at canopen.bitrate_bps
  [[nodiscard]] double fraction() const {
    return capacity_bits > 0.0 ? bits_per_sync / capacity_bits : 0.0;
  }
};
[[nodiscard]] BusLoad estimate_bus_load(const fw::Board& board, const CanopenOptions& options = {});

/// Objects read at start-up before the writes.
inline constexpr std::uint16_t kDeviceTypeIndex = 0x1000;   ///< u32; low word 0x0192 = 402
inline constexpr std::uint16_t kRatedTorqueIndex = 0x6076;  ///< u32 [mN·m]
inline constexpr std::uint32_t kProfile402 = 0x0192;

}  // namespace sonoservo::canopen
