// `sonoservo console`: the operator's menu and the words it speaks (pure logic, no I/O). A line
// the operator types (or a script passes with --command) is parsed into one ConsoleCommand;
// faults, reactions and modes are turned into plain sentences.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::host {

/// What the operator asked for. The numbering follows the following report's menu (§3.7.1):
/// 0 quit, 1 home, 2 workspace view, 3 follow, 4 startup, 5 shutdown, 6 stop, 7 get position,
/// 8 move to pose, 9 hand-eye accuracy test; letters for the rest.
enum class Action : std::uint8_t {
  kQuit,
  kHome,
  kWorkspaceView,
  kFollow,
  kStartup,
  kShutdown,
  kStop,
  kGetPosition,
  kMoveCartesian,  ///< args: x y z [mm, robot base] (or x y z qw qx qy qz)
  kAccuracyTest,   ///< args: [poses N] [radius mm] [rounds]
  kMoveJoint,      ///< args: 1..8 joint targets [mm or rad]
  kSetPort,        ///< args: x y z [mm] [instrument length mm]
  kFaultReset,
  kStatus,
  kWait,  ///< args: seconds; keeps the session and prints FAULT events (for scripts)
  kHelp,
};

struct ConsoleCommand {
  Action action = Action::kHelp;
  std::vector<float> args;
  std::string text;  ///< the line as typed, trimmed (for messages)
};

/// Result of parsing one line: ok, an empty/comment line to skip, or an error sentence.
enum class ParseStatus : std::uint8_t { kOk, kEmpty, kError };

/// Parses "8 10 0 120", "move 10 0 120", "workspace-view", "# comment", ... Names accepted:
/// the menu key, the words of the menu and the protocol's command names (describe.hpp).
/// Numbers must be finite; a count the action does not take is an error.
ParseStatus parse_command(std::string_view line, ConsoleCommand& out, std::string& error);

/// True when the action needs arguments and `args` is empty (the console asks for them).
bool needs_arguments(Action a);
/// The argument prompt for an action that needs arguments ("x y z [mm]").
const char* argument_hint(Action a);
/// The menu key and the name of an action ("8", "move").
const char* menu_key(Action a);
const char* action_name(Action a);

/// The menu as printed by `help` (several lines, each ending in '\n').
std::string menu_text();

/// Plain words for a fault ("host link lost", "the target is lost (marker not visible)").
const char* fault_words(protocol::FaultCode f);
/// Plain words for a reaction ("hold", "controlled stop", "drives disabled").
const char* reaction_words(protocol::Reaction r);
/// Every fault set in `mask` in plain words, joined by ", "; "none" when the mask is 0.
std::string fault_list(std::uint32_t mask);
/// One line for a FAULT event: "fault raised: host link lost (hold)", with the joint when the
/// event names one; "fault cleared: ..." for a cleared one.
std::string fault_event_sentence(const protocol::FaultEvent& e);
/// "refused: the target lies outside the workspace" for a NACK reason.
std::string refusal_sentence(protocol::Reason r);

}  // namespace sonoservo::host
