#include "cli/console_text.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::host {
namespace {

using protocol::FaultCode;
using protocol::Reaction;

struct Entry {
  Action action;
  const char* key;
  const char* name;
  const char* aliases;  ///< space-separated, each followed by a space
  std::size_t min_args;
  std::size_t max_args;
  const char* hint;  ///< argument words, "" when none
  const char* help;
};

// Menu order: the report's switch cases 0–9, then the controller's extra commands.
constexpr std::array<Entry, 16> kEntries{{
    {Action::kQuit, "0", "quit", "q exit ", 0, 0, "", "leave the console"},
    {Action::kHome, "1", "home", "homing ", 0, 0, "", "move to the home pose"},
    {Action::kWorkspaceView, "2", "view", "workspace-view workspace_view workspace ", 0, 0, "",
     "move to the workspace view pose (the tracker sees the set-up)"},
    {Action::kFollow, "3", "follow", "", 0, 0, "",
     "follow streamed goals (`sonoservo track` streams them, not this console)"},
    {Action::kStartup, "4", "startup", "start ", 0, 0, "", "power up and enable the drives"},
    {Action::kShutdown, "5", "shutdown", "", 0, 0, "", "controlled stop, then disable the drives"},
    {Action::kStop, "6", "stop", "stopmove ", 0, 0, "", "stop any motion and hold"},
    {Action::kGetPosition, "7", "pos", "position get-position get-state where ", 0, 0, "",
     "tip position [mm], orientation and joints"},
    {Action::kMoveCartesian, "8", "move", "move-cartesian pose move-pose ", 3, 7, "X Y Z [mm]",
     "move the tool point to X Y Z in the robot base frame"},
    {Action::kAccuracyTest, "9", "accuracy", "hand-eye handeye accuracy-test ", 0, 3,
     "[N [R [ROUNDS]]]", "accuracy test: N poses within R mm of here, commanded vs reached"},
    {Action::kMoveJoint, "j", "joints", "move-joint ", 1, protocol::kMaxJoints, "Q1 .. Qn",
     "move the joints to Q1..Qn [mm or rad]"},
    {Action::kSetPort, "p", "port", "set-port ", 3, 4, "X Y Z [L] [mm]",
     "set the port (fulcrum) at X Y Z, instrument length L"},
    {Action::kFaultReset, "r", "reset", "fault-reset ", 0, 0, "",
     "clear latched faults (repeated up to 1 s while a drive leaves fault)"},
    {Action::kStatus, "s", "status", "", 0, 0, "", "mode, faults, loop statistics, link"},
    {Action::kWait, "w", "wait", "sleep ", 1, 1, "SECONDS",
     "wait, keeping the session and printing fault events"},
    {Action::kHelp, "h", "help", "? menu ", 0, 0, "", "show this menu"},
}};

const Entry& entry(Action a) {
  for (const auto& e : kEntries) {
    if (e.action == a) return e;
  }
  return kEntries.back();
}

bool has_alias(const char* aliases, std::string_view word) {
  std::string_view rest(aliases);
  while (!rest.empty()) {
    const std::size_t sp = rest.find(' ');
    if (rest.substr(0, sp) == word) return true;
    if (sp == std::string_view::npos) break;
    rest.remove_prefix(sp + 1);
  }
  return false;
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> words;
  std::string cur;
  for (const char ch : line) {
    if (std::isspace(static_cast<unsigned char>(ch)) != 0 || ch == ',') {
      if (!cur.empty()) words.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(ch);
    }
  }
  if (!cur.empty()) words.push_back(cur);
  return words;
}

bool parse_number(const std::string& word, float& out) {
  const char* first = word.data();
  const char* last = first + word.size();
  if (first != last && *first == '+') ++first;
  const auto res = std::from_chars(first, last, out);
  return res.ec == std::errc() && res.ptr == last && std::isfinite(out);
}

}  // namespace

ParseStatus parse_command(std::string_view line, ConsoleCommand& out, std::string& error) {
  const std::size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  auto words = split(line);
  if (words.empty()) return ParseStatus::kEmpty;
  std::string verb = words.front();
  for (char& ch : verb) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const Entry* found = nullptr;
  for (const auto& e : kEntries) {
    if (verb == e.key || verb == e.name || has_alias(e.aliases, verb)) found = &e;
  }
  out = ConsoleCommand{};
  out.text.clear();
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out.text.push_back(' ');
    out.text.append(words[i]);
  }
  if (found == nullptr) {
    error = "unknown command '";
    error.append(words.front()).append("' (type h for the menu)");
    return ParseStatus::kError;
  }
  out.action = found->action;
  out.args.reserve(words.size() - 1);
  for (std::size_t i = 1; i < words.size(); ++i) {
    float v = 0.F;
    if (!parse_number(words[i], v)) {
      error.clear();
      error.push_back('\'');
      error.append(words[i]).append("' is not a finite number");
      return ParseStatus::kError;
    }
    out.args.push_back(v);
  }
  const std::size_t n = out.args.size();
  const bool ask_later = n == 0 && needs_arguments(found->action);
  if (!ask_later && (n < found->min_args || n > found->max_args ||
                     (found->action == Action::kMoveCartesian && n != 3 && n != 7))) {
    error = found->name;
    if (found->max_args == 0) {
      error.append(" takes no arguments");
    } else {
      error.append(" takes ").append(found->hint);
      if (found->action == Action::kMoveCartesian) error.append(" (or X Y Z QW QX QY QZ)");
    }
    return ParseStatus::kError;
  }
  if (found->action == Action::kWait && n == 1 && (out.args[0] < 0.F || out.args[0] > 600.F)) {
    error = "wait takes SECONDS from 0 to 600";
    return ParseStatus::kError;
  }
  if (found->action == Action::kAccuracyTest) {
    const std::array<std::pair<float, float>, 3> range{{{1.F, 26.F}, {0.5F, 100.F}, {1.F, 5.F}}};
    const std::array<const char*, 3> what{"poses N", "radius R [mm]", "rounds"};
    for (std::size_t i = 0; i < n; ++i) {
      const bool whole = i == 1 || std::floor(out.args[i]) == out.args[i];
      if (!whole || out.args[i] < range[i].first || out.args[i] > range[i].second) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "accuracy: %s must be %s %g to %g", what[i],
                      i == 1 ? "from" : "a whole number from", static_cast<double>(range[i].first),
                      static_cast<double>(range[i].second));
        error = buf;
        return ParseStatus::kError;
      }
    }
  }
  return ParseStatus::kOk;
}

bool needs_arguments(Action a) {
  return entry(a).min_args > 0;
}

const char* argument_hint(Action a) {
  return entry(a).hint;
}

const char* menu_key(Action a) {
  return entry(a).key;
}

const char* action_name(Action a) {
  return entry(a).name;
}

std::string menu_text() {
  std::string s = "sonoservo console: type the key or the name, then Enter\n";
  for (const auto& e : kEntries) {
    char buf[200];
    std::string call = e.name;
    if (*e.hint != '\0') call.append(" ").append(e.hint);
    std::snprintf(buf, sizeof buf, "  %s  %-26s %s\n", e.key, call.c_str(), e.help);
    s.append(buf);
  }
  s.append(
      "  While the robot moves (home, view, move, joints, accuracy, follow), any key stops it.\n");
  return s;
}

const char* fault_words(FaultCode f) {
  switch (f) {
    case FaultCode::kLinkLost:
      return "host link lost";
    case FaultCode::kLinkDead:
      return "host link dead";
    case FaultCode::kGoalStale:
      return "no fresh goal from the tracker";
    case FaultCode::kTargetInvalid:
      return "the target is lost (marker not visible)";
    case FaultCode::kWorkspace:
      return "outside the workspace";
    case FaultCode::kJointLimit:
      return "a joint limit was reached";
    case FaultCode::kFollowingError:
      return "a joint lags too far behind its setpoint";
    case FaultCode::kOverrun:
      return "the control loop missed its deadlines";
    case FaultCode::kDriveHeartbeat:
      return "a drive stopped answering";
    case FaultCode::kDriveEmergency:
      return "a drive sent an emergency message";
    case FaultCode::kDriveFault:
      return "a drive reports a fault";
    case FaultCode::kBusError:
      return "joint bus error";
    case FaultCode::kForce:
      return "force threshold crossed";
    case FaultCode::kEmergencyStop:
      return "emergency stop";
    case FaultCode::kSpeedLimit:
      return "tool speed limit exceeded";
    case FaultCode::kInternal:
      return "internal check failed";
  }
  return "unknown fault";
}

const char* reaction_words(Reaction r) {
  switch (r) {
    case Reaction::kNone:
      return "no reaction";
    case Reaction::kHold:
      return "hold";
    case Reaction::kControlledStop:
      return "controlled stop";
    case Reaction::kDisable:
      return "drives disabled";
  }
  return "unknown reaction";
}

std::string fault_list(std::uint32_t mask) {
  if (mask == 0) return "none";
  std::string s;
  for (unsigned i = 0; i < 32; ++i) {
    if ((mask & (1U << i)) == 0) continue;
    if (!s.empty()) s.append(", ");
    if (i < protocol::kFaultCodeCount) {
      s.append(fault_words(static_cast<FaultCode>(i)));
    } else {
      s.append("fault ").append(std::to_string(i));
    }
  }
  return s;
}

std::string fault_event_sentence(const protocol::FaultEvent& e) {
  std::string s = e.raised ? "fault raised: " : "fault cleared: ";
  s.append(fault_words(e.code));
  if (e.joint != 0xFF) s.append(" on joint ").append(std::to_string(e.joint + 1));
  if (e.raised) s.append(" (").append(reaction_words(e.reaction)).append(")");
  return s;
}

std::string refusal_sentence(protocol::Reason r) {
  std::string s = "refused: ";
  s.append(protocol::explain(r));
  return s;
}

}  // namespace sonoservo::host
