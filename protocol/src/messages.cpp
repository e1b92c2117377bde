#include "sonoservo/protocol/messages.hpp"

#include <cmath>
#include <type_traits>

#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::protocol {
namespace {

constexpr std::size_t kHelloSize = 24;
constexpr std::size_t kWelcomeSize = 44;
constexpr std::size_t kHeartbeatSize = 22;
constexpr std::size_t kGoalSize = 34;
constexpr std::size_t kCommandFixed = 8;
constexpr std::size_t kAckSize = 12;
constexpr std::size_t kNackSize = 20;
constexpr std::size_t kStateFixed = 72;
constexpr std::size_t kFaultSize = 20;
constexpr float kMaxSpeedMmS = 6553.5F;

constexpr CodecResult fail(Reason r, std::uint16_t field) {
  return CodecResult{r, field};
}

CodecResult check_position(std::span<const float> v, std::uint16_t field) {
  for (float x : v) {
    if (!std::isfinite(x)) return fail(Reason::kNotFinite, field);
    if (std::abs(x) > kMaxAbsPosition) return fail(Reason::kOutOfRange, field);
  }
  return {};
}

CodecResult check_unit_quat(const QuatWxyz& q, std::uint16_t field) {
  double n2 = 0.0;
  for (float c : q) {
    if (!std::isfinite(c)) return fail(Reason::kNotFinite, field);
    n2 += static_cast<double>(c) * c;
  }
  if (std::abs(std::sqrt(n2) - 1.0) > 1e-3) return fail(Reason::kOutOfRange, field);
  return {};
}

// Argument counts each command accepts: [min, max], or a pair of exact counts.
bool args_ok(CommandCode code, std::uint8_t n) {
  switch (code) {
    case CommandCode::kMoveJoint:
      return n >= 1 && n <= kMaxJoints;
    case CommandCode::kMoveCartesian:
      return n == 3 || n == 7;
    case CommandCode::kSetPort:
      return n == 3 || n == 4;
    default:
      return n == 0;
  }
}

// ---- validation shared by encoder and decoder -------------------------------------------------

CodecResult validate(const Hello& m) {
  if (m.version_min == 0) return fail(Reason::kOutOfRange, 1);
  if (m.version_min > m.version_max) return fail(Reason::kOutOfRange, 2);
  return {};
}
CodecResult validate(const Welcome& m) {
  if (m.session_id == 0) return fail(Reason::kOutOfRange, 0);
  if (m.version == 0) return fail(Reason::kOutOfRange, 3);
  if (m.n_joints > kMaxJoints) return fail(Reason::kOutOfRange, 4);
  return {};
}
// Timestamps are readings of a monotonic clock: never negative. (Receivers subtract them; a
// negative value would let a peer overflow that arithmetic.)
CodecResult validate(const Heartbeat& m) {
  if (m.time_ns < 0) return fail(Reason::kOutOfRange, 0);
  if (m.echo_time_ns < 0) return fail(Reason::kOutOfRange, 1);
  return {};
}
CodecResult validate(const Goal& m) {
  if (m.sample_time_ns < 0) return fail(Reason::kOutOfRange, 1);
  if (static_cast<std::uint8_t>(m.frame) >= kFrameIdCount) return fail(Reason::kUnknownFrame, 2);
  if (auto r = check_position(m.position_mm, 4); !r.ok()) return r;
  if (m.has_orientation) {
    if (auto r = check_unit_quat(m.orientation_wxyz, 5); !r.ok()) return r;
  }
  if (!std::isfinite(m.speed_limit_mm_s)) return fail(Reason::kNotFinite, 6);
  if (m.speed_limit_mm_s < 0.F || m.speed_limit_mm_s > kMaxSpeedMmS) {
    return fail(Reason::kOutOfRange, 6);
  }
  return {};
}
CodecResult validate(const Command& m) {
  const auto code = static_cast<std::uint8_t>(m.code);
  if (code == 0 || code > kCommandCodeMax) return fail(Reason::kUnknownCommand, 1);
  if (m.arg_count > kMaxCommandArgs || !args_ok(m.code, m.arg_count)) {
    return fail(Reason::kBadArguments, 2);
  }
  const std::span<const float> args(m.args.data(), m.arg_count);
  if (auto r = check_position(args, 4); !r.ok()) return r;
  if (m.code == CommandCode::kMoveCartesian && m.arg_count == 7) {
    const QuatWxyz q{m.args[3], m.args[4], m.args[5], m.args[6]};
    if (auto r = check_unit_quat(q, 4); !r.ok()) return r;
  }
  if (m.code == CommandCode::kSetPort && m.arg_count == 4 && !(m.args[3] > 0.F)) {
    return fail(Reason::kOutOfRange, 4);
  }
  return {};
}
CodecResult validate(const Ack& m) {
  if (!is_known_type(static_cast<std::uint8_t>(m.ref_type))) return fail(Reason::kOutOfRange, 2);
  if (static_cast<std::uint8_t>(m.mode) > kModeMax) return fail(Reason::kOutOfRange, 4);
  return {};
}
CodecResult validate(const Nack& m) {
  if (m.version_min == 0) return fail(Reason::kOutOfRange, 7);
  if (m.version_min > m.version_max) return fail(Reason::kOutOfRange, 8);
  return {};
}
CodecResult validate(const State& m) {
  if (m.time_ns < 0) return fail(Reason::kOutOfRange, 0);
  if (static_cast<std::uint8_t>(m.mode) > kModeMax) return fail(Reason::kOutOfRange, 3);
  if ((m.flags & state_flags::kReserved) != 0) return fail(Reason::kReservedBits, 4);
  if (m.n_joints > kMaxJoints) return fail(Reason::kOutOfRange, 5);
  if (auto r = check_position(m.tip_position_mm, 7); !r.ok()) return r;
  if (auto r = check_unit_quat(m.tip_orientation_wxyz, 8); !r.ok()) return r;
  const std::size_t n = m.n_joints;
  if (auto r = check_position(std::span<const float>(m.joint_position.data(), n), 14); !r.ok()) {
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(m.joint_velocity[i])) return fail(Reason::kNotFinite, 15);
  }
  return {};
}
CodecResult validate(const FaultEvent& m) {
  if (m.time_ns < 0) return fail(Reason::kOutOfRange, 0);
  if (!std::isfinite(m.value)) return fail(Reason::kNotFinite, 2);
  if (static_cast<std::uint8_t>(m.code) >= kFaultCodeCount) return fail(Reason::kOutOfRange, 3);
  if (static_cast<std::uint8_t>(m.reaction) > 3) return fail(Reason::kOutOfRange, 4);
  return {};
}

// ---- writers ---------------------------------------------------------------------------------

void write(Writer& w, const Hello& m) {
  w.bytes(m.host_nonce);
  w.u8(m.version_min);
  w.u8(m.version_max);
  w.u16(0);
  w.u32(m.host_id);
}
void write(Writer& w, const Welcome& m) {
  w.u32(m.session_id);
  w.bytes(m.host_nonce);
  w.bytes(m.controller_nonce);
  w.u8(m.version);
  w.u8(m.n_joints);
  w.u16(0);
  w.u32(m.board_id);
}
void write(Writer& w, const Heartbeat& m) {
  w.i64(m.time_ns);
  w.i64(m.echo_time_ns);
  w.u32(m.echo_hold_ns);
  w.u8(m.status);
  w.u8(0);
}
CodecResult write_goal(Writer& w, const Goal& m) {
  PackedQuat pq{};
  if (m.has_orientation) {
    if (auto r = pack_quat(m.orientation_wxyz, pq); r != Reason::kNone) return fail(r, 5);
  }
  std::uint8_t flags = 0;
  if (m.target_valid) flags |= goal_flags::kTargetValid;
  if (m.has_orientation) {
    flags |= goal_flags::kHasOrientation;
    flags |= static_cast<std::uint8_t>(pq.dropped_index << goal_flags::kQuatIndexShift);
  }
  w.u32(m.goal_id);
  w.i64(m.sample_time_ns);
  w.u8(static_cast<std::uint8_t>(m.frame));
  w.u8(flags);
  for (float v : m.position_mm) w.f32(v);
  for (std::int16_t v : pq.small) w.i16(v);
  w.u16(static_cast<std::uint16_t>(std::lround(m.speed_limit_mm_s * 10.0F)));
  return {};
}
void write(Writer& w, const Command& m) {
  w.u32(m.request_id);
  w.u8(static_cast<std::uint8_t>(m.code));
  w.u8(m.arg_count);
  w.u16(0);
  for (std::size_t i = 0; i < m.arg_count; ++i) w.f32(m.args[i]);
}
void write(Writer& w, const Ack& m) {
  w.u32(m.request_id);
  w.u32(m.ref_seq);
  w.u8(static_cast<std::uint8_t>(m.ref_type));
  w.u8(m.command);
  w.u8(static_cast<std::uint8_t>(m.mode));
  w.u8(0);
}
void write(Writer& w, const Nack& m) {
  w.u32(m.request_id);
  w.u32(m.ref_seq);
  w.u32(m.ref_session);
  w.u8(m.ref_type);
  w.u8(m.command);
  w.u16(static_cast<std::uint16_t>(m.reason));
  w.u16(m.detail);
  w.u8(m.version_min);
  w.u8(m.version_max);
}
void write(Writer& w, const State& m) {
  w.i64(m.time_ns);
  w.u32(m.last_goal_id);
  w.u32(m.active_faults);
  w.u8(static_cast<std::uint8_t>(m.mode));
  w.u8(m.flags);
  w.u8(m.n_joints);
  w.u8(0);
  for (float v : m.tip_position_mm) w.f32(v);
  for (float v : m.tip_orientation_wxyz) w.f32(v);
  w.u32(m.loop.period_p50_ns);
  w.u32(m.loop.period_p99_ns);
  w.u32(m.loop.period_max_ns);
  w.u32(m.loop.overruns);
  w.u64(m.loop.cycles);
  for (std::size_t i = 0; i < m.n_joints; ++i) w.f32(m.joint_position[i]);
  for (std::size_t i = 0; i < m.n_joints; ++i) w.f32(m.joint_velocity[i]);
}
void write(Writer& w, const FaultEvent& m) {
  w.i64(m.time_ns);
  w.u32(m.active_faults);
  w.f32(m.value);
  w.u8(static_cast<std::uint8_t>(m.code));
  w.u8(static_cast<std::uint8_t>(m.reaction));
  w.u8(m.raised ? 1 : 0);
  w.u8(m.joint);
}

// ---- readers (size already checked) ----------------------------------------------------------

CodecResult read(Reader& r, Hello& m) {
  r.bytes(m.host_nonce);
  m.version_min = r.u8();
  m.version_max = r.u8();
  if (r.u16() != 0) return fail(Reason::kReservedBits, 3);
  m.host_id = r.u32();
  return validate(m);
}
CodecResult read(Reader& r, Welcome& m) {
  m.session_id = r.u32();
  r.bytes(m.host_nonce);
  r.bytes(m.controller_nonce);
  m.version = r.u8();
  m.n_joints = r.u8();
  if (r.u16() != 0) return fail(Reason::kReservedBits, 5);
  m.board_id = r.u32();
  return validate(m);
}
CodecResult read(Reader& r, Heartbeat& m) {
  m.time_ns = r.i64();
  m.echo_time_ns = r.i64();
  m.echo_hold_ns = r.u32();
  m.status = r.u8();
  if (r.u8() != 0) return fail(Reason::kReservedBits, 4);
  return validate(m);
}
CodecResult read(Reader& r, Goal& m) {
  m.goal_id = r.u32();
  m.sample_time_ns = r.i64();
  const std::uint8_t frame = r.u8();
  if (frame >= kFrameIdCount) return fail(Reason::kUnknownFrame, 2);
  m.frame = static_cast<FrameId>(frame);
  const std::uint8_t flags = r.u8();
  if ((flags & goal_flags::kReserved) != 0) return fail(Reason::kReservedBits, 3);
  m.target_valid = (flags & goal_flags::kTargetValid) != 0;
  m.has_orientation = (flags & goal_flags::kHasOrientation) != 0;
  for (float& v : m.position_mm) v = r.f32();
  PackedQuat pq;
  for (std::int16_t& v : pq.small) v = r.i16();
  pq.dropped_index = static_cast<std::uint8_t>((flags & goal_flags::kQuatIndexMask) >>
                                               goal_flags::kQuatIndexShift);
  m.speed_limit_mm_s = static_cast<float>(r.u16()) * 0.1F;
  if (m.has_orientation) {
    if (auto reason = unpack_quat(pq, m.orientation_wxyz); reason != Reason::kNone) {
      return fail(reason, 5);
    }
  } else {
    if (pq.dropped_index != 0 || pq.small[0] != 0 || pq.small[1] != 0 || pq.small[2] != 0) {
      return fail(Reason::kReservedBits, 5);
    }
    m.orientation_wxyz = {1.F, 0.F, 0.F, 0.F};
  }
  return validate(m);
}
CodecResult read(Reader& r, Command& m, std::size_t payload_size) {
  m.request_id = r.u32();
  const std::uint8_t code = r.u8();
  if (code == 0 || code > kCommandCodeMax) return fail(Reason::kUnknownCommand, 1);
  m.code = static_cast<CommandCode>(code);
  m.arg_count = r.u8();
  if (r.u16() != 0) return fail(Reason::kReservedBits, 3);
  if (m.arg_count > kMaxCommandArgs) return fail(Reason::kBadArguments, 2);
  if (payload_size != kCommandFixed + std::size_t{4} * m.arg_count)
    return fail(Reason::kBadLength, 2);
  for (std::size_t i = 0; i < m.arg_count; ++i) m.args[i] = r.f32();
  return validate(m);
}
CodecResult read(Reader& r, Ack& m) {
  m.request_id = r.u32();
  m.ref_seq = r.u32();
  const std::uint8_t t = r.u8();
  if (!is_known_type(t)) return fail(Reason::kOutOfRange, 2);
  m.ref_type = static_cast<MsgType>(t);
  m.command = r.u8();
  const std::uint8_t mode = r.u8();
  if (mode > kModeMax) return fail(Reason::kOutOfRange, 4);
  m.mode = static_cast<Mode>(mode);
  if (r.u8() != 0) return fail(Reason::kReservedBits, 5);
  return validate(m);
}
CodecResult read(Reader& r, Nack& m) {
  m.request_id = r.u32();
  m.ref_seq = r.u32();
  m.ref_session = r.u32();
  m.ref_type = r.u8();
  m.command = r.u8();
  m.reason = static_cast<Reason>(r.u16());
  m.detail = r.u16();
  m.version_min = r.u8();
  m.version_max = r.u8();
  return validate(m);
}
CodecResult read(Reader& r, State& m, std::size_t payload_size) {
  m.time_ns = r.i64();
  m.last_goal_id = r.u32();
  m.active_faults = r.u32();
  const std::uint8_t mode = r.u8();
  if (mode > kModeMax) return fail(Reason::kOutOfRange, 3);
  m.mode = static_cast<Mode>(mode);
  m.flags = r.u8();
  m.n_joints = r.u8();
  if (r.u8() != 0) return fail(Reason::kReservedBits, 6);
  if (m.n_joints > kMaxJoints) return fail(Reason::kOutOfRange, 5);
  if (payload_size != kStateFixed + std::size_t{8} * m.n_joints) return fail(Reason::kBadLength, 5);
  for (float& v : m.tip_position_mm) v = r.f32();
  for (float& v : m.tip_orientation_wxyz) v = r.f32();
  m.loop.period_p50_ns = r.u32();
  m.loop.period_p99_ns = r.u32();
  m.loop.period_max_ns = r.u32();
  m.loop.overruns = r.u32();
  m.loop.cycles = r.u64();
  for (std::size_t i = 0; i < m.n_joints; ++i) m.joint_position[i] = r.f32();
  for (std::size_t i = 0; i < m.n_joints; ++i) m.joint_velocity[i] = r.f32();
  return validate(m);
}
CodecResult read(Reader& r, FaultEvent& m) {
  m.time_ns = r.i64();
  m.active_faults = r.u32();
  m.value = r.f32();
  const std::uint8_t code = r.u8();
  if (code >= kFaultCodeCount) return fail(Reason::kOutOfRange, 3);
  m.code = static_cast<FaultCode>(code);
  const std::uint8_t reaction = r.u8();
  if (reaction > 3) return fail(Reason::kOutOfRange, 4);
  m.reaction = static_cast<Reaction>(reaction);
  const std::uint8_t raised = r.u8();
  if (raised > 1) return fail(Reason::kOutOfRange, 5);
  m.raised = raised == 1;
  m.joint = r.u8();
  return validate(m);
}

// Exact payload size of fixed-size types; 0 for the variable-size COMMAND and STATE.
std::size_t fixed_size(MsgType t) {
  switch (t) {
    case MsgType::kHello:
      return kHelloSize;
    case MsgType::kWelcome:
      return kWelcomeSize;
    case MsgType::kHeartbeat:
      return kHeartbeatSize;
    case MsgType::kGoal:
      return kGoalSize;
    case MsgType::kAck:
      return kAckSize;
    case MsgType::kNack:
      return kNackSize;
    case MsgType::kFault:
      return kFaultSize;
    case MsgType::kCommand:
    case MsgType::kState:
      return 0;
  }
  return 0;
}

}  // namespace

bool is_known_type(std::uint8_t type) {
  switch (static_cast<MsgType>(type)) {
    case MsgType::kHello:
    case MsgType::kWelcome:
    case MsgType::kHeartbeat:
    case MsgType::kGoal:
    case MsgType::kCommand:
    case MsgType::kAck:
    case MsgType::kNack:
    case MsgType::kState:
    case MsgType::kFault:
      return true;
  }
  return false;
}

TypeDirection direction_of(MsgType t) {
  switch (t) {
    case MsgType::kHello:
    case MsgType::kGoal:
    case MsgType::kCommand:
      return {true, false};
    case MsgType::kHeartbeat:
      return {true, true};
    case MsgType::kWelcome:
    case MsgType::kAck:
    case MsgType::kNack:
    case MsgType::kState:
    case MsgType::kFault:
      return {false, true};
  }
  return {false, false};
}

MsgType type_of(const Message& m) {
  static constexpr MsgType kTypes[] = {MsgType::kHello, MsgType::kWelcome, MsgType::kHeartbeat,
                                       MsgType::kGoal,  MsgType::kCommand, MsgType::kAck,
                                       MsgType::kNack,  MsgType::kState,   MsgType::kFault};
  static_assert(std::size(kTypes) == std::variant_size_v<Message>);
  return kTypes[m.index()];
}

CodecResult encode_payload(const Message& m, std::span<std::uint8_t> out, std::size_t& written) {
  written = 0;
  Writer w(out);
  CodecResult result = std::visit(
      [&w](const auto& msg) -> CodecResult {
        if (auto r = validate(msg); !r.ok()) return r;
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, Goal>) {
          return write_goal(w, msg);
        } else {
          write(w, msg);
          return {};
        }
      },
      m);
  if (!result.ok()) return result;
  if (!w.ok()) return fail(Reason::kBadLength, 0xFFFF);
  written = w.size();
  return {};
}

CodecResult decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload, Message& out) {
  if (!is_known_type(type)) return fail(Reason::kOutOfRange, 0xFFFF);
  const auto t = static_cast<MsgType>(type);
  const std::size_t fixed = fixed_size(t);
  if (fixed != 0 && payload.size() != fixed) return fail(Reason::kBadLength, 0xFFFF);
  if (t == MsgType::kCommand && payload.size() < kCommandFixed) {
    return fail(Reason::kBadLength, 0xFFFF);
  }
  if (t == MsgType::kState && payload.size() < kStateFixed) {
    return fail(Reason::kBadLength, 0xFFFF);
  }
  Reader r(payload);
  switch (t) {
    case MsgType::kHello:
      return read(r, out.emplace<Hello>());
    case MsgType::kWelcome:
      return read(r, out.emplace<Welcome>());
    case MsgType::kHeartbeat:
      return read(r, out.emplace<Heartbeat>());
    case MsgType::kGoal:
      return read(r, out.emplace<Goal>());
    case MsgType::kCommand:
      return read(r, out.emplace<Command>(), payload.size());
    case MsgType::kAck:
      return read(r, out.emplace<Ack>());
    case MsgType::kNack:
      return read(r, out.emplace<Nack>());
    case MsgType::kState:
      return read(r, out.emplace<State>(), payload.size());
    case MsgType::kFault:
      return read(r, out.emplace<FaultEvent>());
  }
  return fail(Reason::kOutOfRange, 0xFFFF);
}

}  // namespace sonoservo::protocol
