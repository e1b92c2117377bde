#include "canopen/pdo_config.hpp"

#include <cmath>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"

namespace sonoservo::canopen {
namespace {

constexpr std::uint32_t kCobIdInvalid = 0x8000'0000;  ///< bit 31 of 14xxh/18xxh:01

constexpr std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

/// Disable, clear the mapping, map `entries`, set the count, enable: the order CiA 301 asks.
/// `every`: transmission type, synchronous every `every` SYNCs (1 … 240).
void add_pdo(DriveConfigPlan& p, std::uint16_t comm_index, std::uint32_t cob_id,
             std::span<const std::uint32_t> entries, std::uint8_t every) {
  const auto map_index = static_cast<std::uint16_t>(comm_index + 0x200U);
  p.add(comm_index, 1, kCobIdInvalid | cob_id, 4);
  p.add(comm_index, 2, every, 1);
  p.add(map_index, 0, 0, 1);
  std::uint8_t sub = 1;
  for (const std::uint32_t e : entries) p.add(map_index, sub++, e, 4);
  p.add(map_index, 0, static_cast<std::uint32_t>(entries.size()), 1);
  p.add(comm_index, 1, cob_id, 4);
}

}  // namespace

void DriveConfigPlan::add(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                          std::uint8_t size, bool optional) {
  if (count == writes.size()) return;  // capacity is sized for the longest plan (tests check)
  writes[count++] = SdoWrite{index, sub, value, size, optional};
}

OpMode op_mode_of(fw::DriveMode mode) {
  switch (mode) {
    case fw::DriveMode::kPosition:
      return OpMode::kCyclicPosition;
    case fw::DriveMode::kVelocity:
      return OpMode::kCyclicVelocity;
    case fw::DriveMode::kTorque:
      break;
  }
  return OpMode::kCyclicTorque;
}

std::uint32_t target_mapping_of(fw::DriveMode mode) {
  switch (mode) {
    case fw::DriveMode::kPosition:
      return map_entry(0x607A, 0, 32);
    case fw::DriveMode::kVelocity:
      return map_entry(0x60FF, 0, 32);
    case fw::DriveMode::kTorque:
      break;
  }
  return map_entry(0x6071, 0, 16);
}

std::uint8_t rpdo1_length(fw::DriveMode mode) {
  return mode == fw::DriveMode::kTorque ? 5 : 7;
}

bool interpolation_period(std::int64_t period_ns, std::uint8_t& mantissa, std::int8_t& exponent) {
  if (period_ns <= 0) return false;
  std::int64_t unit_ns = 1'000'000'000;  // 10^0 s
  for (int e = 0; e >= -9; --e) {
    if (period_ns % unit_ns == 0 && period_ns / unit_ns <= 255) {
      mantissa = static_cast<std::uint8_t>(period_ns / unit_ns);
      exponent = static_cast<std::int8_t>(e);
      return true;
    }
    unit_ns /= 10;
  }
  return false;
}

std::uint8_t clamp_every(std::uint8_t v) {
  return v < 1 ? 1 : (v > 240 ? 240 : v);
}

DriveConfigPlan build_drive_config(const fw::Board& board, std::size_t joint,
                                   const CanopenOptions& options) {
  const std::int64_t sync_period_ns = board.period_ns * clamp_every(options.sync_divider);
  DriveConfigPlan p;
  const fw::JointConfig& j = board.joints[joint];
  const std::uint32_t node = j.bus_node_id;
  const fw::CanopenConfig& co = board.canopen;

  // Producer heartbeat [ms], u16.
  const std::int64_t hb_ms = co.heartbeat_producer_ns / 1'000'000;
  p.add(0x1017, 0, static_cast<std::uint32_t>(hb_ms < 0 ? 0 : (hb_ms > 0xFFFF ? 0xFFFF : hb_ms)),
        2);

  const std::array<std::uint32_t, 3> rpdo1{
      map_entry(0x6040, 0, 16), target_mapping_of(j.drive_mode), map_entry(0x6060, 0, 8)};
  add_pdo(p, 0x1400, kRpdo1Base + node, rpdo1, 1);
  const std::array<std::uint32_t, 3> tpdo1{map_entry(0x6041, 0, 16), map_entry(0x6064, 0, 32),
                                           map_entry(0x6061, 0, 8)};
  add_pdo(p, 0x1800, kTpdo1Base + node, tpdo1, 1);
  const std::array<std::uint32_t, 2> tpdo2{map_entry(0x606C, 0, 32), map_entry(0x6077, 0, 16)};
  add_pdo(p, 0x1801, kTpdo2Base + node, tpdo2, clamp_every(options.tpdo2_every));

  // The PDOs this master does not use: disabled so they put nothing on the bus. Optional,
  // since a drive may not implement them.
  p.add(0x1401, 1, kCobIdInvalid | (kRpdo2Base + node), 4, true);
  p.add(0x1402, 1, kCobIdInvalid | (kRpdo3Base + node), 4, true);
  p.add(0x1403, 1, kCobIdInvalid | (kRpdo4Base + node), 4, true);
  p.add(0x1802, 1, kCobIdInvalid | (kTpdo3Base + node), 4, true);
  p.add(0x1803, 1, kCobIdInvalid | (kTpdo4Base + node), 4, true);

  // Communication cycle period [µs] (for drives that watch the SYNC interval): optional.
  p.add(0x1006, 0, static_cast<std::uint32_t>(sync_period_ns / 1000), 4, true);

  // Initial mode of operation and the interpolation period of the cyclic modes.
  p.add(0x6060, 0, static_cast<std::uint8_t>(op_mode_of(j.drive_mode)), 1);
  std::uint8_t mantissa = 1;
  std::int8_t exponent = -3;
  (void)interpolation_period(sync_period_ns, mantissa, exponent);
  p.add(0x60C2, 1, mantissa, 1);
  p.add(0x60C2, 2, static_cast<std::uint8_t>(exponent), 1);

  if (co.homing == fw::HomingKind::kDrive) {
    p.add(0x6098, 0, static_cast<std::uint8_t>(co.homing_method), 1);
    // 607Ch home offset: the position the drive reads after homing. The board's home pose, so
    // the reference (switch, index or, method 35, where the axis stands) is the home pose.
    const double counts = board.home[static_cast<Eigen::Index>(joint)] / j.encoder_step();
    p.add(0x607C, 0, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(counts))), 4);
  }
  return p;
}

BusLoad estimate_bus_load(const fw::Board& board, const CanopenOptions& options) {
  BusLoad load;
  const unsigned every = clamp_every(options.tpdo2_every);
  const double sync_ns = static_cast<double>(board.period_ns * clamp_every(options.sync_divider));
  auto bits_of = [](std::uint8_t len) {
    can::CanFrame f;
    f.len = len;
    return can::wire_bits_worst(f);
  };
  load.bits_per_sync = bits_of(0);  // SYNC
  load.frames_per_sync = 1;
  for (std::size_t i = 0; i < board.n_joints; ++i) {
    load.bits_per_sync += bits_of(rpdo1_length(board.joints[i].drive_mode)) + bits_of(kTpdo1Length);
    load.bits_per_sync += static_cast<double>(bits_of(kTpdo2Length)) / every;
    load.frames_per_sync += every == 1 ? 3U : 2U;
    if (board.canopen.heartbeat_producer_ns > 0) {
      load.bits_per_sync +=
          bits_of(1) * sync_ns / static_cast<double>(board.canopen.heartbeat_producer_ns);
    }
  }
  load.capacity_bits = static_cast<double>(board.canopen.bitrate_bps) * sync_ns / 1e9;
  return load;
}

}  // namespace sonoservo::canopen
