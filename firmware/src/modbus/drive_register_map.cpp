#include "modbus/drive_register_map.hpp"

#include <cmath>
#include <limits>

namespace sonoservo::fw::modbus {

namespace {

constexpr double kTwoPi = 6.283185307179586;

std::uint16_t as_register(std::int16_t v) {
  return static_cast<std::uint16_t>(v);
}

std::int16_t as_i16(std::uint16_t r) {
  return static_cast<std::int16_t>(r);
}

}  // namespace

ModeCode mode_code(DriveMode m) {
  switch (m) {
    case DriveMode::kPosition:
      return ModeCode::kPosition;
    case DriveMode::kVelocity:
      return ModeCode::kVelocity;
    case DriveMode::kTorque:
      return ModeCode::kTorque;
  }
  return ModeCode::kPosition;
}

void encode_i32(std::int32_t v, WordOrder order, std::uint16_t* out) {
  const auto u = static_cast<std::uint32_t>(v);
  const auto hi = static_cast<std::uint16_t>(u >> 16U);
  const auto lo = static_cast<std::uint16_t>(u & 0xFFFFU);
  if (order == WordOrder::kHighFirst) {
    out[0] = hi;
    out[1] = lo;
  } else {
    out[0] = lo;
    out[1] = hi;
  }
}

std::int32_t decode_i32(const std::uint16_t* in, WordOrder order) {
  const std::uint32_t hi = order == WordOrder::kHighFirst ? in[0] : in[1];
  const std::uint32_t lo = order == WordOrder::kHighFirst ? in[1] : in[0];
  return static_cast<std::int32_t>((hi << 16U) | lo);
}

CommandRegisters encode_command(const DriveCommand& c, WordOrder order) {
  CommandRegisters r{};
  r[reg::kControl - kCommandStart] = c.control;
  r[reg::kMode - kCommandStart] = static_cast<std::uint16_t>(c.mode);
  encode_i32(c.target_position_counts, order, &r[reg::kTargetPosition - kCommandStart]);
  encode_i32(c.target_velocity_counts_s, order, &r[reg::kTargetVelocity - kCommandStart]);
  r[reg::kTargetTorque - kCommandStart] = as_register(c.target_torque_permille);
  return r;
}

DriveCommand decode_command(const CommandRegisters& r, WordOrder order) {
  DriveCommand c;
  c.control = r[reg::kControl - kCommandStart];
  c.mode = static_cast<ModeCode>(r[reg::kMode - kCommandStart]);
  c.target_position_counts = decode_i32(&r[reg::kTargetPosition - kCommandStart], order);
  c.target_velocity_counts_s = decode_i32(&r[reg::kTargetVelocity - kCommandStart], order);
  c.target_torque_permille = as_i16(r[reg::kTargetTorque - kCommandStart]);
  return c;
}

StatusRegisters encode_status(const DriveStatus& s, WordOrder order) {
  StatusRegisters r{};
  r[reg::kStatus - kStatusStart] = s.status;
  r[reg::kFaultCode - kStatusStart] = s.fault_code;
  encode_i32(s.actual_position_counts, order, &r[reg::kActualPosition - kStatusStart]);
  encode_i32(s.actual_velocity_counts_s, order, &r[reg::kActualVelocity - kStatusStart]);
  r[reg::kActualTorque - kStatusStart] = as_register(s.actual_torque_permille);
  return r;
}

DriveStatus decode_status(const StatusRegisters& r, WordOrder order) {
  DriveStatus s;
  s.status = r[reg::kStatus - kStatusStart];
  s.fault_code = r[reg::kFaultCode - kStatusStart];
  s.actual_position_counts = decode_i32(&r[reg::kActualPosition - kStatusStart], order);
  s.actual_velocity_counts_s = decode_i32(&r[reg::kActualVelocity - kStatusStart], order);
  s.actual_torque_permille = as_i16(r[reg::kActualTorque - kStatusStart]);
  return s;
}

double counts_per_ju(const JointConfig& j) {
  return static_cast<double>(j.encoder_counts_per_rev) * j.gear_ratio / kTwoPi;
}

double counts_to_ju(const JointConfig& j, double counts) {
  return counts / counts_per_ju(j);
}

std::int32_t ju_to_counts(const JointConfig& j, double value_ju) {
  const double c = std::round(value_ju * counts_per_ju(j));
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  if (!(c == c)) return 0;  // NaN
  if (c >= kMax) return std::numeric_limits<std::int32_t>::max();
  if (c <= kMin) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(c);
}

std::int16_t effort_to_permille(const JointConfig& j, double effort) {
  if (!(j.effort_max > 0.0) || !(effort == effort)) return 0;
  const double p = std::round(effort / j.effort_max * 1000.0);
  if (p >= 32767.0) return 32767;
  if (p <= -32767.0) return -32767;
  return static_cast<std::int16_t>(p);
}

double permille_to_effort(const JointConfig& j, std::int16_t permille) {
  return static_cast<double>(permille) / 1000.0 * j.effort_max;
}

std::string_view exception_message(std::uint8_t code) {
  switch (code) {
    case 1:
      return "illegal function";
    case 2:
      return "illegal data address";
    case 3:
      return "illegal data value";
    case 4:
      return "server device failure";
    case 5:
      return "acknowledge";
    case 6:
      return "server device busy";
    case 7:
      return "negative acknowledge";
    case 8:
      return "memory parity error";
    case 10:
      return "gateway path unavailable";
    case 11:
      return "gateway target device failed to respond";
    default:
      return "unknown exception";
  }
}

}  // namespace sonoservo::fw::modbus
