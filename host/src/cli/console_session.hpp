// `sonoservo console`: one operator command against the controller (OS shell: it pumps the
// SessionClient). Every wait is bounded and keeps the session heartbeating; while the robot
// moves, a key press on the terminal (or SIGINT) sends STOP. Output: results on stdout,
// refusals and errors on stderr, FAULT events as they arrive.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "cli/console_text.hpp"
#include "cli/console_tty.hpp"
#include "cli/session_client.hpp"
#include "link/host_link.hpp"

namespace sonoservo::host {

struct ConsoleTimings {
  double motion_timeout_s = 30.0;  ///< longest home/view/move before the console stops it [s]
  double enable_timeout_s = 5.0;   ///< startup until idle, shutdown until off [s]
  double reset_window_s = 1.0;     ///< fault reset repeated this long while FAULT_ACTIVE [s]
  double settle_timeout_s = 2.0;   ///< accuracy test: longest wait for the joints to rest [s]
  double link_lost_s = 1.0;        ///< no authentic frame this long: connection lost [s]
};

/// What one command came to.
enum class Outcome : std::uint8_t {
  kOk,
  kFailed,    ///< refused, faulted, timed out, or stopped by the operator
  kQuit,      ///< the operator asked to leave
  kLinkLost,  ///< the controller stopped answering
};

class Console {
 public:
  /// `keys`: the terminal for the any-key stop, or nullptr (only SIGINT/SIGTERM stop motion).
  /// `interactive`: follow waits for a key (otherwise it only commands FOLLOW).
  Console(HostLink& link, SessionClient& session, Terminal* keys, bool interactive,
          const ConsoleTimings& t);

  /// Opens the session: true once authenticated and a STATE arrived within timeout_s.
  bool connect(double timeout_s);
  /// Runs one parsed command (arguments present when the action needs them).
  Outcome run(const ConsoleCommand& c);
  /// Pumps the session for up to timeout_ms, printing FAULT events and link changes.
  void idle(int timeout_ms);
  /// True while authentic frames keep arriving.
  [[nodiscard]] bool link_ok() const;
  /// One line: "mode idle, homed, drives enabled, faults: none".
  [[nodiscard]] std::string mode_line() const;

 private:
  void pump();
  std::optional<protocol::Reason> send(protocol::CommandCode code,
                                       std::span<const float> args = {});
  bool command_ok(protocol::CommandCode code, std::span<const float> args = {});
  bool wait_state(const std::function<bool()>& pred, double timeout_s);
  bool fresh_state();
  enum class Motion : std::uint8_t { kDone, kStopped, kEnded, kTimeout, kLinkLost };
  Motion wait_motion(const char* what, bool announce);
  bool stop_now(const char* why);
  bool settle();
  Outcome motion(protocol::CommandCode code, std::span<const float> args, const char* what);
  Outcome follow();
  Outcome fault_reset();
  Outcome accuracy(const ConsoleCommand& c);
  void print_position();
  void print_status();

  HostLink& link_;
  SessionClient& s_;
  Terminal* keys_;
  bool interactive_;
  ConsoleTimings t_;
  bool was_up_ = false;
};

}  // namespace sonoservo::host
