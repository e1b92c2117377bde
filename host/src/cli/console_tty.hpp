// The console's terminal (OS shell over termios and poll): reading operator lines without
// blocking the session's heartbeats, the any-key stop during motion (non-canonical, no echo,
// restored always, also on SIGINT/SIGTERM), and the interrupt flag those signals set.
#pragma once

#include <termios.h>

#include <string>

namespace sonoservo::host {

/// Installs SIGINT, SIGTERM and SIGHUP handlers that only set a flag (async-signal-safe);
/// the previous handlers come back with restore_signal_handlers().
void install_signal_handlers();
void restore_signal_handlers();
/// True once one of those signals arrived since the last clear_interrupt().
bool interrupted();
/// The signal that set the flag (SIGINT: the operator's Ctrl-C), 0 when none.
int last_signal();
void clear_interrupt();

/// Operator input on one file descriptor (stdin): whole lines for commands, single key presses
/// while the robot moves. Never blocks longer than the timeout it is given.
class Terminal {
 public:
  explicit Terminal(int fd = 0);
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  [[nodiscard]] bool is_tty() const { return tty_; }

  enum class Line { kLine, kNone, kEnd };
  /// Waits up to timeout_ms for a complete line (without its '\n'): kLine, kNone (nothing yet)
  /// or kEnd (end of input; a last line without '\n' is returned first as kLine).
  Line poll_line(std::string& line, int timeout_ms);

  /// Key mode on a tty: non-canonical, no echo, type-ahead discarded. No effect elsewhere.
  /// Calls nest: the settings come back at the end_keys() of the outermost begin_keys().
  void begin_keys();
  /// True when a key was pressed since begin_keys() (the bytes are consumed) or a signal came.
  bool key_pressed();
  /// Back to the saved terminal settings (line mode, echo) when the outermost scope ends.
  void end_keys();

 private:
  int fd_;
  bool tty_ = false;
  bool raw_ = false;
  bool eof_ = false;
  int depth_ = 0;
  termios saved_{};
  std::string buf_;
};

/// Key mode for one scope: begin_keys() now, end_keys() when the scope ends (also by return or
/// exception).
class KeyScope {
 public:
  explicit KeyScope(Terminal* t) : t_(t) {
    if (t_ != nullptr) t_->begin_keys();
  }
  ~KeyScope() {
    if (t_ != nullptr) t_->end_keys();
  }
  KeyScope(const KeyScope&) = delete;
  KeyScope& operator=(const KeyScope&) = delete;

 private:
  Terminal* t_;
};

}  // namespace sonoservo::host
