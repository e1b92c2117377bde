// Records the real-time loop hands to the telemetry thread (pure logic): one CycleSample per
// (decimated) cycle, one LogEvent per thing worth a log line. Both are trivially copyable and of
// fixed size, so the loop fills them on the stack and pushes them into an SpscRing; all text is
// built later, on the consumer side (format.hpp). The event constructors below are constexpr and
// allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::telemetry {

/// Most joints a sample carries (the controller's and the protocol's joint capacity).
inline constexpr std::size_t kMaxJoints = 8;
static_assert(kMaxJoints == protocol::kMaxJoints);

/// One control cycle, as measured and as commanded. Joint values are in the joint's own unit:
/// rad for revolute, mm for prismatic joints; efforts N·m (revolute) or N (prismatic). Entries
/// past n_joints are zero. Positions are in the robot base frame.
struct CycleSample {
  std::int64_t time_ns = 0;          ///< cycle wake-up, monotonic clock [ns]
  std::uint64_t cycle = 0;           ///< cycle index since start (gaps: decimation or drops)
  std::int64_t wake_latency_ns = 0;  ///< wake-up time − deadline [ns]
  std::int64_t compute_ns = 0;       ///< wake-up to end of the cycle's work [ns]
  std::uint32_t faults = 0;          ///< active fault bits (bit N = protocol::FaultCode N)
  std::uint32_t last_goal_id = 0;    ///< id of the last GOAL applied
  protocol::Mode mode = protocol::Mode::kOff;
  std::uint8_t n_joints = 0;                    ///< joints in use (≤ kMaxJoints)
  bool overrun = false;                         ///< the wake-up missed its deadline
  std::array<double, kMaxJoints> q{};           ///< measured joint positions [rad or mm]
  std::array<double, kMaxJoints> q_ref{};       ///< reference joint positions [rad or mm]
  std::array<double, kMaxJoints> effort{};      ///< measured joint efforts [N·m or N]
  std::array<double, kMaxJoints> effort_ref{};  ///< commanded joint efforts [N·m or N]
  std::array<double, 3> tool_ref_mm{};          ///< tool/tip reference position x y z [mm]
  std::array<double, 3> tool_mm{};              ///< tool/tip measured position x y z [mm]
};
static_assert(std::is_trivially_copyable_v<CycleSample>);

/// Copies the first `n` values of `src` (e.g. an Eigen JointVector's data()) into `dst` and zeroes
/// the rest. No allocation.
constexpr void copy_joints(std::array<double, kMaxJoints>& dst, const double* src, std::size_t n) {
  for (std::size_t i = 0; i < kMaxJoints; ++i) dst[i] = i < n ? src[i] : 0.0;
}

enum class Severity : std::uint8_t { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

/// What happened. The meaning of LogEvent::arg and ::value per code is given by the constructor
/// of the same name in namespace `event`.
enum class EventCode : std::uint8_t {
  kStartup = 1,
  kSessionOpened = 2,
  kSessionClosed = 3,
  kModeChange = 4,
  kCommandAccepted = 5,
  kCommandRefused = 6,
  kGoalRefused = 7,
  kFaultRaised = 8,
  kFaultCleared = 9,
  kOverrun = 10,
  kLinkCounters = 11,
  kShutdown = 12,
};
inline constexpr std::uint8_t kEventCodeMin = 1;
inline constexpr std::uint8_t kEventCodeMax = 12;

/// One log event: a code and a few numbers; the text is made by format_event(). 64 bytes.
struct LogEvent {
  std::int64_t time_ns = 0;  ///< monotonic clock [ns]
  std::array<std::int64_t, 5> arg{};
  double value = 0.0;
  EventCode code = EventCode::kStartup;
  Severity severity = Severity::kInfo;
};
static_assert(std::is_trivially_copyable_v<LogEvent>);
static_assert(sizeof(LogEvent) == 64);

/// A sentence for the operator from the RT side (a joint bus's fault message: "joint 1 'y'
/// (node 2): no heartbeat for 21 ms"). Fixed size; longer text is cut.
struct TextNote {
  std::int64_t time_ns = 0;  ///< monotonic clock [ns]
  Severity severity = Severity::kInfo;
  std::uint8_t size = 0;  ///< bytes used in text
  std::array<char, 118> text{};
};
static_assert(std::is_trivially_copyable_v<TextNote>);
static_assert(sizeof(TextNote) == 128);

/// Event constructors (constexpr, no allocation): the RT side calls these.
namespace event {

constexpr LogEvent make(std::int64_t t_ns, EventCode c, Severity s,
                        std::array<std::int64_t, 5> args = {}, double value = 0.0) {
  LogEvent e;
  e.time_ns = t_ns;
  e.code = c;
  e.severity = s;
  e.arg = args;
  e.value = value;
  return e;
}

/// The loop is about to start: joints, period [ns], whether SCHED_FIFO took effect.
constexpr LogEvent startup(std::int64_t t_ns, std::size_t n_joints, std::int64_t period_ns,
                           bool realtime) {
  return make(t_ns, EventCode::kStartup, Severity::kInfo,
              {static_cast<std::int64_t>(n_joints), period_ns, realtime ? 1 : 0});
}
constexpr LogEvent session_opened(std::int64_t t_ns, std::uint32_t session_id) {
  return make(t_ns, EventCode::kSessionOpened, Severity::kInfo, {session_id});
}
constexpr LogEvent session_closed(std::int64_t t_ns, std::uint32_t session_id) {
  return make(t_ns, EventCode::kSessionClosed, Severity::kInfo, {session_id});
}
constexpr LogEvent mode_change(std::int64_t t_ns, protocol::Mode from, protocol::Mode to) {
  return make(t_ns, EventCode::kModeChange, Severity::kInfo,
              {static_cast<std::int64_t>(from), static_cast<std::int64_t>(to)});
}
/// A COMMAND was accepted (ACK); `mode_after` is the mode the ACK reports.
constexpr LogEvent command_accepted(std::int64_t t_ns, protocol::CommandCode cmd,
                                    std::uint32_t request_id, protocol::Mode mode_after) {
  return make(t_ns, EventCode::kCommandAccepted, Severity::kInfo,
              {static_cast<std::int64_t>(cmd), request_id, static_cast<std::int64_t>(mode_after)});
}
/// A COMMAND was refused (NACK) for `reason`.
constexpr LogEvent command_refused(std::int64_t t_ns, protocol::CommandCode cmd,
                                   std::uint32_t request_id, protocol::Reason reason) {
  return make(t_ns, EventCode::kCommandRefused, Severity::kWarning,
              {static_cast<std::int64_t>(cmd), request_id, static_cast<std::int64_t>(reason)});
}
/// A GOAL was refused (NACK) for `reason`.
constexpr LogEvent goal_refused(std::int64_t t_ns, std::uint32_t goal_id, protocol::Reason reason) {
  return make(t_ns, EventCode::kGoalRefused, Severity::kWarning,
              {goal_id, static_cast<std::int64_t>(reason)});
}
/// A fault was raised; `value` is the offending quantity (unit of the fault, docs/safety.md),
/// `joint` the joint index or −1; `active` the fault bits after the change. Severity: error for
/// a disabling fault, warning otherwise.
constexpr LogEvent fault_raised(std::int64_t t_ns, protocol::FaultCode code,
                                protocol::Reaction reaction, double value, int joint,
                                std::uint32_t active) {
  return make(t_ns, EventCode::kFaultRaised,
              reaction == protocol::Reaction::kDisable ? Severity::kError : Severity::kWarning,
              {static_cast<std::int64_t>(code), static_cast<std::int64_t>(reaction), joint, active},
              value);
}
constexpr LogEvent fault_cleared(std::int64_t t_ns, protocol::FaultCode code,
                                 std::uint32_t active) {
  return make(t_ns, EventCode::kFaultCleared, Severity::kInfo,
              {static_cast<std::int64_t>(code), active});
}
/// A wake-up missed its deadline by `late_ns`; `consecutive` and `total` overruns so far.
constexpr LogEvent overrun(std::int64_t t_ns, std::int64_t late_ns, std::uint32_t consecutive,
                           std::uint64_t total) {
  return make(t_ns, EventCode::kOverrun, Severity::kWarning,
              {late_ns, consecutive, static_cast<std::int64_t>(total)});
}
/// Link counters so far (e.g. once a minute and at shutdown): frames accepted, bad MAC, replays,
/// no session, malformed (protocol::Counters::rx_malformed).
constexpr LogEvent link_counters(std::int64_t t_ns, std::uint64_t accepted, std::uint64_t bad_mac,
                                 std::uint64_t replay, std::uint64_t no_session,
                                 std::uint64_t malformed) {
  return make(t_ns, EventCode::kLinkCounters, Severity::kInfo,
              {static_cast<std::int64_t>(accepted), static_cast<std::int64_t>(bad_mac),
               static_cast<std::int64_t>(replay), static_cast<std::int64_t>(no_session),
               static_cast<std::int64_t>(malformed)});
}
/// The loop stopped after `cycles` cycles with `overruns` overruns.
constexpr LogEvent shutdown(std::int64_t t_ns, std::uint64_t cycles, std::uint64_t overruns) {
  return make(t_ns, EventCode::kShutdown, Severity::kInfo,
              {static_cast<std::int64_t>(cycles), static_cast<std::int64_t>(overruns)});
}

}  // namespace event
}  // namespace sonoservo::telemetry
