// A scripted host's side of one controller session (OS shell: it pumps a HostLink): the demo
// and the cross-process bus tests use it to command the controller and watch its STATE.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "link/host_link.hpp"
#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::host {

/// Monotonic time [ns] (steady_clock), the clock the session stamps frames with.
std::int64_t session_now_ns();
/// Wall-clock time [ns since the Unix epoch] (system_clock): OpenIGTLink timestamps.
std::int64_t wall_clock_ns();
/// A sender's wall-clock stamp [ns] on the session clock: `stamp_rt_ns` − `rt_minus_mono_ns`
/// (wall_clock_ns() − session_now_ns(), taken once) when that is within 1 s of now (the
/// sender shares this machine's clock), else now (a stamp of 0 or another machine's clock).
std::int64_t stamp_to_session_ns(std::int64_t stamp_rt_ns, std::int64_t rt_minus_mono_ns);

/// Pumps the link and keeps what a scripted host needs to know: the latest STATE, ACK/NACK of
/// the command in flight, fault events. Prints refusals and raised faults unless quiet.
class SessionClient {
 public:
  explicit SessionClient(HostLink& link, bool quiet = false) : link_(link), quiet_(quiet) {}

  /// Sends what is due (HELLO, HEARTBEAT) and takes in every waiting datagram.
  void pump();
  /// Receives only: sends nothing, not even heartbeats (a host that hangs) for `seconds`.
  void go_silent(double seconds);
  /// Pumps until pred() or timeout [s]; true if pred() held.
  bool wait_for(const std::function<bool()>& pred, double timeout_s);
  /// Sends a command and waits (1 s) for its ACK/NACK: the NACK reason, kNone for ACK, or
  /// nullopt on timeout.
  std::optional<protocol::Reason> command(protocol::CommandCode code,
                                          std::span<const float> args = {});
  /// Sends one GOAL [mm, robot base frame] with an optional speed limit [mm/s] (0: the
  /// board's) and the time of the image it came from [ns, session clock] (0: now); false when
  /// it could not be sent.
  bool goal(const std::array<float, 3>& p, bool valid, float speed_limit_mm_s = 0.F,
            std::int64_t sample_time_ns = 0);
  /// Id of the last GOAL sent (0 before the first).
  [[nodiscard]] std::uint32_t last_goal_id() const { return goal_id_; }
  /// True when fault `f` is active in the latest STATE.
  [[nodiscard]] bool has_fault(protocol::FaultCode f) const {
    return (state.active_faults & (1U << static_cast<unsigned>(f))) != 0;
  }

  protocol::State state;
  std::uint64_t states = 0;
  std::optional<protocol::Nack> last_nack;
  std::uint64_t nack_reasons = 0;  ///< bit r: a NACK with reason r arrived
  std::uint64_t nacks = 0;         ///< NACKs received
  std::vector<protocol::FaultEvent> faults;

 private:
  [[gnu::format(printf, 2, 3)]] void say(const char* fmt, ...) const;

  HostLink& link_;
  bool quiet_ = false;
  std::uint32_t request_id_ = 0;
  std::uint32_t goal_id_ = 0;
  std::uint32_t waiting_id_ = 0;
  bool answered_ = false;
  protocol::Reason refused_ = protocol::Reason::kNone;
};

}  // namespace sonoservo::host
