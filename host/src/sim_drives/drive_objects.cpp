// The default object dictionary of a simulated drive and the board → drive configuration.
#include <cmath>

#include "sim_drives/cia402_drive.hpp"

namespace sonoservo::host::sim_drives {
namespace {

constexpr double kTwoPi = 6.283185307179586;

/// 6502h: bit (mode − 1) per supported mode.
std::uint32_t supported_modes(bool torque_plant) {
  const auto bit = [](std::int8_t m) { return 1U << static_cast<unsigned>(m - 1); };
  std::uint32_t v = bit(op_mode::kHoming);
  if (torque_plant) return v | bit(op_mode::kCst);
  return v | bit(op_mode::kCsp) | bit(op_mode::kCsv);
}

}  // namespace

double counts_per_ju(const DriveConfig& c) {
  return c.gear_ratio * static_cast<double>(c.counts_per_rev) / kTwoPi;
}

double motor_torque_per_effort(const DriveConfig& c) {
  const double g = std::max(c.gear_ratio, 1e-12);
  return c.type == fw::JointType::kPrismatic ? 1.0 / (1000.0 * g) : 1.0 / g;
}

DriveConfig drive_config_from_board(const fw::Board& board, std::size_t i) {
  const fw::JointConfig& j = board.joints[i];
  DriveConfig c;
  c.node_id = j.bus_node_id;
  c.joint = i;
  c.type = j.type;
  c.gear_ratio = j.gear_ratio;
  c.counts_per_rev = j.encoder_counts_per_rev;
  c.torque_plant = j.drive_mode == fw::DriveMode::kTorque;
  c.following_error_max = j.following_error_max;
  // Rated torque: the motor torque at the simulated motor's saturation [mN·m].
  const double rated_mnm = j.sim.effort_max * motor_torque_per_effort(c) * 1000.0;
  c.rated_torque_mnm = static_cast<std::uint32_t>(std::max(1.0, std::round(rated_mnm)));
  return c;
}

void Cia402Drive::build_dictionary(ObjectDictionary& od) const {
  od = ObjectDictionary{};
  const std::uint8_t id = cfg_.node_id;
  constexpr Access kRo = Access::kRo;
  constexpr Access kRw = Access::kRw;
  constexpr Access kConst = Access::kConst;
  // CiA 301 communication profile.
  od.add(0x1000, 0, 4, kConst, false, kDeviceTypeServo);
  od.add(0x1001, 0, 1, kRo, true, 0);
  od.add_string(0x1008, 0, "sonoservo sim CiA 402 drive");
  od.add_string(0x1009, 0, "sim");
  od.add_string(0x100A, 0, "0.1.0");
  od.add(0x1006, 0, 4, kRw, false, 0);  // communication cycle period [µs]
  od.add(0x1014, 0, 4, kRo, false, canopen::kEmcyBase + id);
  od.add(0x1017, 0, 2, kRw, false, 0);
  od.add(0x1018, 0, 1, kConst, false, 4);
  od.add(0x1018, 1, 4, kConst, false, 0x0000'0000);  // vendor id: none registered
  od.add(0x1018, 2, 4, kConst, false, 0x0053'5344);  // product code "DSS"
  od.add(0x1018, 3, 4, kConst, false, 0x0001'0000);  // revision 1.0
  od.add(0x1018, 4, 4, kConst, false, id);           // serial number: the node id
  constexpr std::array<std::uint32_t, kPdoCount> kRpdoBase{
      canopen::kRpdo1Base, canopen::kRpdo2Base, canopen::kRpdo3Base, canopen::kRpdo4Base};
  constexpr std::array<std::uint32_t, kPdoCount> kTpdoBase{
      canopen::kTpdo1Base, canopen::kTpdo2Base, canopen::kTpdo3Base, canopen::kTpdo4Base};
  for (std::size_t n = 0; n < kPdoCount; ++n) {
    const std::uint32_t rx_cob = (kRpdoBase[n] + id) | (n == 0 ? 0U : kPdoInvalid);
    const std::uint16_t rc = pdo_comm_index(false, n);
    od.add(rc, 0, 1, kConst, false, 2);
    od.add(rc, 1, 4, kRw, false, rx_cob);
    od.add(rc, 2, 1, kRw, false, 1);
    const std::uint32_t tx_cob = (kTpdoBase[n] + id) | (n <= 1 ? 0U : kPdoInvalid);
    const std::uint16_t tc = pdo_comm_index(true, n);
    od.add(tc, 0, 1, kConst, false, 5);
    od.add(tc, 1, 4, kRw, false, tx_cob);
    od.add(tc, 2, 1, kRw, false, 1);
    od.add(tc, 3, 2, kRw, false, 0);  // inhibit time [100 µs]
    od.add(tc, 5, 2, kRw, false, 0);  // event timer [ms]
    for (const bool tpdo : {false, true}) {
      const std::uint16_t m = pdo_map_index(tpdo, n);
      od.add(m, 0, 1, kRw, false, 0);
      for (std::uint8_t s = 1; s <= kMaxMapEntries; ++s) od.add(m, s, 4, kRw, false, 0);
    }
  }
  // CiA 402 device profile.
  od.add(0x603F, 0, 2, kRo, true, 0);
  od.add(0x6040, 0, 2, kRw, true, 0);
  od.add(0x6041, 0, 2, kRo, true, 0);
  od.add(0x6060, 0, 1, kRw, true, 0);
  od.add(0x6061, 0, 1, kRo, true, 0);
  od.add(0x6064, 0, 4, kRo, true, 0);
  od.add(0x6067, 0, 4, kRw, false, 20);  // position window [counts]
  od.add(0x606C, 0, 4, kRo, true, 0);
  od.add(0x6071, 0, 2, kRw, true, 0);
  od.add(0x6076, 0, 4, kConst, false, cfg_.rated_torque_mnm);
  od.add(0x6077, 0, 2, kRo, true, 0);
  od.add(0x607A, 0, 4, kRw, true, 0);
  od.add(0x607C, 0, 4, kRw, false, 0);  // home offset [counts]
  od.add(0x6098, 0, 1, kRw, false, 35);
  od.add(0x60C2, 0, 1, kConst, false, 2);
  od.add(0x60C2, 1, 1, kRw, false, 1);                              // period value
  od.add(0x60C2, 2, 1, kRw, false, static_cast<std::uint8_t>(-3));  // × 10^-3 s
  od.add(0x60FF, 0, 4, kRw, true, 0);
  od.add(0x6502, 0, 4, kConst, false, supported_modes(cfg_.torque_plant));
  // Default mappings: the master rewrites them, these are what a drive ships with.
  const auto map = [&od](std::uint16_t index, std::initializer_list<std::uint32_t> entries) {
    std::uint8_t s = 0;
    for (const std::uint32_t e : entries) od.set(index, ++s, e);
    od.set(index, 0, s);
  };
  map(0x1600, {map_entry(0x6040, 0, 16), map_entry(0x607A, 0, 32), map_entry(0x6060, 0, 8)});
  map(0x1A00, {map_entry(0x6041, 0, 16), map_entry(0x6064, 0, 32), map_entry(0x6061, 0, 8)});
  map(0x1A01, {map_entry(0x606C, 0, 32), map_entry(0x6077, 0, 16)});
}

}  // namespace sonoservo::host::sim_drives
