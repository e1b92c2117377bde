#include "cli/console.hpp"

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "cli/cli_common.hpp"
#include "cli/console_session.hpp"
#include "cli/console_text.hpp"
#include "cli/console_tty.hpp"
#include "cli/session_client.hpp"
#include "link/host_link.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"
#include "sonoservo/protocol_io/udp.hpp"

namespace sonoservo::host {
namespace {

/// Restores the signal handlers when the console ends, however it ends.
struct SignalScope {
  SignalScope() {
    clear_interrupt();
    install_signal_handlers();
  }
  ~SignalScope() { restore_signal_handlers(); }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;
};

/// Waits for one line from the terminal while the session keeps heartbeating. False at the end
/// of input or on a signal.
bool read_line(Terminal& term, Console& console, std::string& line) {
  for (;;) {
    if (interrupted()) return false;
    const auto r = term.poll_line(line, 20);
    if (r == Terminal::Line::kLine) return true;
    if (r == Terminal::Line::kEnd) return false;
    console.idle(0);
  }
}

/// Parses a line; asks for the arguments when the operator gave a bare "8" or "move" on a
/// terminal. Returns false (and prints why) when the line is not a command.
bool parse_interactive(Terminal& term, Console& console, const std::string& line,
                       ConsoleCommand& cmd, bool& skip) {
  std::string error;
  skip = false;
  const ParseStatus ps = parse_command(line, cmd, error);
  if (ps == ParseStatus::kEmpty) {
    skip = true;
    return true;
  }
  if (ps == ParseStatus::kError) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return false;
  }
  if (!needs_arguments(cmd.action) || !cmd.args.empty()) return true;
  std::printf("%s: %s ? ", action_name(cmd.action), argument_hint(cmd.action));
  std::fflush(stdout);
  std::string more;
  if (!read_line(term, console, more)) return false;
  std::string full = action_name(cmd.action);
  full.append(" ").append(more);
  if (parse_command(full, cmd, error) != ParseStatus::kOk || cmd.args.empty()) {
    if (cmd.args.empty()) {
      error = action_name(cmd.action);
      error.append(" takes ").append(argument_hint(cmd.action));
    }
    std::fprintf(stderr, "%s\n", error.c_str());
    return false;
  }
  return true;
}

void leaving_note(bool enabled) {
  if (enabled) {
    std::printf(
        "leaving with the drives enabled: the controller's host watchdogs will hold the robot, "
        "then stop it and raise host link dead; shut down first to leave it off\n");
  }
}

/// "'TEXT': PROBLEM" for an option error about one --command.
std::string quoted(const std::string& text, const std::string& problem) {
  std::string s = "'";
  s.append(text).append("': ").append(problem);
  return s;
}

int run_interactive(Terminal& term, Console& console, const SessionClient& s, bool menu) {
  if (menu) std::printf("%s", menu_text().c_str());
  for (;;) {
    std::printf("sonoservo> ");
    std::fflush(stdout);
    std::string line;
    if (!read_line(term, console, line)) {
      std::printf("\n%s\n", interrupted() ? "interrupted: leaving the console" : "end of input");
      break;
    }
    ConsoleCommand cmd;
    bool skip = false;
    if (!parse_interactive(term, console, line, cmd, skip) || skip) {
      if (interrupted()) break;
      continue;
    }
    const Outcome o = console.run(cmd);
    if (o == Outcome::kQuit) break;
    if (interrupted() && last_signal() != SIGINT) break;  // SIGTERM/SIGHUP: leave
  }
  leaving_note((s.state.flags & protocol::state_flags::kEnabled) != 0);
  return 0;
}

/// Runs one scripted line; returns −1 to go on, or the exit code.
int run_script_line(Console& console, const std::string& line, std::size_t index) {
  ConsoleCommand cmd;
  std::string error;
  const ParseStatus ps = parse_command(line, cmd, error);
  if (ps == ParseStatus::kEmpty) return -1;
  if (ps == ParseStatus::kOk && needs_arguments(cmd.action) && cmd.args.empty()) {
    error = action_name(cmd.action);
    error.append(" takes ").append(argument_hint(cmd.action));
    if (cmd.action == Action::kMoveCartesian) error.append(" (or X Y Z QW QX QY QZ)");
    std::fprintf(stderr, "error: command %zu '%s': %s\n", index, line.c_str(), error.c_str());
    return 2;
  }
  if (ps == ParseStatus::kError) {
    std::fprintf(stderr, "error: command %zu '%s': %s\n", index, line.c_str(), error.c_str());
    return 2;
  }
  std::printf("> %s\n", cmd.text.c_str());
  std::fflush(stdout);
  const Outcome o = console.run(cmd);
  if (o == Outcome::kQuit) return 0;
  if (o == Outcome::kLinkLost) {
    std::fprintf(stderr, "failed: connection to the controller lost during '%s'\n",
                 cmd.text.c_str());
    return 1;
  }
  if (o == Outcome::kFailed) {
    std::fprintf(stderr, "failed: '%s' (command %zu); the script stops here\n", cmd.text.c_str(),
                 index);
    return 1;
  }
  if (interrupted()) {
    std::fprintf(stderr, "interrupted after '%s'\n", cmd.text.c_str());
    return 1;
  }
  return -1;
}

}  // namespace

CLI::App* add_console_command(CLI::App& app, ConsoleOptions& opt) {
  auto* c = app.add_subcommand(
      "console",
      "operator console against a running controller: startup, home, view, follow, stop, "
      "position, move, port, fault reset, accuracy test, status (docs/console.md)");
  c->add_option("--key", opt.key, "pre-shared key file (sonoservo keygen), mode 0600")->required();
  c->add_option("--controller", opt.controller, "controller HOST:PORT or [v6]:PORT")
      ->capture_default_str();
  c->add_option("-c,--command", opt.commands,
                "run this menu command (repeat for several, in order), then exit; the first "
                "refusal exits 1");
  c->add_option("--connect-timeout", opt.connect_timeout_s, "longest wait for the session [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 60.0));
  c->add_option("--motion-timeout", opt.motion_timeout_s,
                "longest home/view/move before the console stops it [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  c->add_flag("--no-menu", opt.no_menu, "interactive: do not print the menu at start");
  return c;
}

int run_console(const ConsoleOptions& opt) {
  if (!protocol::crypto_init()) {
    std::fprintf(stderr, "sonoservo console: libsodium failed to initialise\n");
    return 1;
  }
  protocol::Key key{};
  std::string error;
  if (!protocol_io::load_key_file(opt.key, key, error)) return option_error("--key", error);
  protocol_io::Address addr;
  if (!protocol_io::parse_endpoint(opt.controller, protocol::kDefaultPort, addr, error)) {
    return option_error("--controller", error);
  }
  // Validate a script before connecting: a typo must not leave a half-run sequence.
  for (std::size_t i = 0; i < opt.commands.size(); ++i) {
    ConsoleCommand cmd;
    if (parse_command(opt.commands[i], cmd, error) == ParseStatus::kError) {
      return option_error("--command", quoted(opt.commands[i], error));
    }
    if (needs_arguments(cmd.action) && cmd.args.empty()) {
      std::string e = action_name(cmd.action);
      e.append(" takes ").append(argument_hint(cmd.action));
      return option_error("--command", quoted(opt.commands[i], e));
    }
  }

  SignalScope signals;
  HostLink link(key, protocol::EndpointConfig{});
  if (!link.open(addr, error)) {
    std::fprintf(stderr, "sonoservo console: %s\n", error.c_str());
    return 1;
  }
  SessionClient session(link, true);
  Terminal term(0);
  const bool scripted = !opt.commands.empty() || !term.is_tty();
  ConsoleTimings timings;
  timings.motion_timeout_s = opt.motion_timeout_s;
  Console console(link, session, &term, !scripted, timings);
  if (!console.connect(opt.connect_timeout_s)) {
    std::fprintf(stderr,
                 "sonoservo console: no session with the controller at %s within %.1f s: it is "
                 "not running there, or it holds a different key than %s (fingerprint %s)\n",
                 addr.to_string().c_str(), opt.connect_timeout_s, opt.key.c_str(),
                 protocol_io::key_fingerprint(key).c_str());
    return 1;
  }

  if (!scripted) return run_interactive(term, console, session, !opt.no_menu);
  std::size_t index = 0;
  for (const auto& line : opt.commands) {
    const int rc = run_script_line(console, line, ++index);
    if (rc >= 0) return rc;
  }
  if (opt.commands.empty()) {  // commands from a pipe or file on stdin, one per line
    std::string line;
    while (read_line(term, console, line)) {
      const int rc = run_script_line(console, line, ++index);
      if (rc >= 0) return rc;
    }
    if (interrupted()) {
      std::fprintf(stderr, "interrupted\n");
      return 1;
    }
  }
  return 0;
}

}  // namespace sonoservo::host
