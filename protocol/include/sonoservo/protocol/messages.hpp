// Message structs of protocol version 1 and their payload codec.
// Payload encoding writes into a caller's buffer; decoding reads from a byte span and validates
// every field (finite floats, documented ranges, reserved bits zero). Nothing allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <variant>

#include "sonoservo/protocol/quat.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

/// host → controller: asks for a new session. Sent with session_id 0.
struct Hello {
  Nonce host_nonce{};
  std::uint8_t version_min = kVersionMin;
  std::uint8_t version_max = kVersionMax;
  std::uint32_t host_id = 0;  ///< free-form identifier of the host program instance
};

/// controller → host: the session the host asked for. Sent with session_id 0.
struct Welcome {
  std::uint32_t session_id = 0;  ///< new, non-zero session id
  Nonce host_nonce{};            ///< echo of the HELLO's nonce (freshness)
  Nonce controller_nonce{};
  std::uint8_t version = kVersionMax;  ///< version chosen for the session
  std::uint8_t n_joints = 0;
  std::uint32_t board_id = 0;  ///< identifier of the board description the controller runs
};

/// Both ways: liveness and clock/round-trip measurement.
struct Heartbeat {
  std::int64_t time_ns = 0;  ///< sender's monotonic clock when sent [ns]
  std::int64_t echo_time_ns =
      0;  ///< time_ns of the last heartbeat received from the peer, 0 if none
  std::uint32_t echo_hold_ns = 0;  ///< time between receiving that heartbeat and sending this [ns]
  std::uint8_t status = 0;         ///< sender status: controller Mode, host 1 = tracking
};

/// host → controller: streamed tip target.
struct Goal {
  std::uint32_t goal_id = 0;        ///< increasing; a goal not newer than the last applied is stale
  std::int64_t sample_time_ns = 0;  ///< host clock time of the image/pose the goal came from [ns]
  FrameId frame = FrameId::kRobotBase;
  bool target_valid = true;  ///< false: target lost ("marker lost"), the robot holds
  bool has_orientation = false;
  std::array<float, 3> position_mm{};             ///< target tip position in `frame` [mm]
  QuatWxyz orientation_wxyz{1.F, 0.F, 0.F, 0.F};  ///< instrument orientation in `frame`
  float speed_limit_mm_s = 0.F;  ///< 0: board default; sent in 0.1 mm/s steps, ≤ 6553.5
};

/// host → controller: operator command; answered by ACK or NACK with the same request_id.
struct Command {
  std::uint32_t request_id = 0;
  CommandCode code = CommandCode::kGetState;
  std::uint8_t arg_count = 0;
  std::array<float, kMaxCommandArgs> args{};  ///< meaning per CommandCode (types.hpp)
};

/// controller → host: the referenced frame was accepted.
struct Ack {
  std::uint32_t request_id = 0;  ///< COMMAND request_id or GOAL goal_id
  std::uint32_t ref_seq = 0;     ///< sequence number of the acknowledged frame
  MsgType ref_type = MsgType::kCommand;
  std::uint8_t command = 0;  ///< CommandCode for a COMMAND, else 0
  Mode mode = Mode::kOff;    ///< controller mode after acting on it
};

/// controller → host: the referenced frame was refused; nothing moved because of it.
struct Nack {
  std::uint32_t request_id = 0;
  std::uint32_t ref_seq = 0;
  std::uint32_t ref_session = 0;  ///< session id the refused frame carried
  std::uint8_t ref_type = 0;      ///< raw type byte of the refused frame
  std::uint8_t command = 0;
  Reason reason = Reason::kNone;  ///< unknown values are kept as sent (forward compatibility)
  std::uint16_t detail = 0;       ///< reason-specific: field index, joint index, …
  std::uint8_t version_min = kVersionMin;  ///< versions the sender speaks
  std::uint8_t version_max = kVersionMax;
};

/// Loop timing statistics of the controller (over the last statistics window).
struct LoopStats {
  std::uint32_t period_p50_ns = 0;
  std::uint32_t period_p99_ns = 0;
  std::uint32_t period_max_ns = 0;
  std::uint32_t overruns = 0;  ///< total deadline overruns since start
  std::uint64_t cycles = 0;    ///< total cycles since start
};

/// controller → host: periodic state.
struct State {
  std::int64_t time_ns = 0;  ///< controller monotonic clock [ns]
  std::uint32_t last_goal_id = 0;
  std::uint32_t active_faults = 0;  ///< bit N set: FaultCode N active
  Mode mode = Mode::kOff;
  std::uint8_t flags = 0;  ///< state_flags
  std::uint8_t n_joints = 0;
  std::array<float, 3> tip_position_mm{};
  QuatWxyz tip_orientation_wxyz{1.F, 0.F, 0.F, 0.F};
  LoopStats loop;
  std::array<float, kMaxJoints> joint_position{};  ///< [rad or mm]
  std::array<float, kMaxJoints> joint_velocity{};  ///< [rad/s or mm/s]
};

/// controller → host: a fault was raised or cleared.
struct FaultEvent {
  std::int64_t time_ns = 0;
  std::uint32_t active_faults = 0;  ///< mask after this event
  float value = 0.F;                ///< measured quantity that tripped it (units per code)
  FaultCode code = FaultCode::kInternal;
  Reaction reaction = Reaction::kNone;
  bool raised = true;         ///< false: cleared
  std::uint8_t joint = 0xFF;  ///< joint index, 0xFF: none
};

using Message =
    std::variant<Hello, Welcome, Heartbeat, Goal, Command, Ack, Nack, State, FaultEvent>;

/// Type byte of a message.
MsgType type_of(const Message& m);

/// Result of validating or decoding: kNone or the reason, and the index of the offending field.
struct CodecResult {
  Reason reason = Reason::kNone;
  std::uint16_t field = 0;  ///< 0-based field index within the message (docs/protocol.md)
  [[nodiscard]] bool ok() const { return reason == Reason::kNone; }
};

/// Encodes m's payload into out. Validates first: an invalid message is never encoded.
/// On success `written` is the payload size.
CodecResult encode_payload(const Message& m, std::span<std::uint8_t> out, std::size_t& written);

/// Decodes and validates a payload of the given type. kUnknownCommand etc. as applicable;
/// an unknown type gives kOutOfRange with field 0xFFFF (callers check is_known_type first).
CodecResult decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload, Message& out);

/// True for the type bytes this version defines.
bool is_known_type(std::uint8_t type);

/// Which direction a message type travels (HEARTBEAT: both, reported as `both = true`).
struct TypeDirection {
  bool host_to_controller;
  bool controller_to_host;
};
TypeDirection direction_of(MsgType t);

}  // namespace sonoservo::protocol
