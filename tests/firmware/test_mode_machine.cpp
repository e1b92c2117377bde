// The mode machine: the documented table equals the code's table, cell by cell, and the
// properties a user relies on hold for every mode.
#include "app/mode_machine.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::fw {
namespace {

using protocol::Mode;
using protocol::Reason;

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  std::getline(ss, cell, '|');  // before the first bar
  while (std::getline(ss, cell, '|')) {
    const auto b = cell.find_first_not_of(' ');
    const auto e = cell.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

std::string expected_cell(Mode m, Event e) {
  const Transition t = transition(m, e);
  if (t.allowed) return protocol::to_string(t.next);
  switch (t.refusal) {
    case Reason::kBusy:
      return "✗ busy";
    case Reason::kFaultActive:
      return "✗ fault";
    default:
      return "✗ illegal";
  }
}

TEST(ModeMachine, DocumentedTableMatchesCode) {
  std::ifstream in(SONOSERVO_DOCS_DIR "/controller.md");
  ASSERT_TRUE(in) << "cannot open docs/controller.md";
  std::string line;
  bool inside = false;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.find("mode-table:begin") != std::string::npos) {
      inside = true;
      continue;
    }
    if (line.find("mode-table:end") != std::string::npos) break;
    if (!inside || line.rfind("| ", 0) != 0 || line.rfind("| event", 0) == 0) continue;
    const auto c = cells(line);
    ASSERT_EQ(c.size(), kModeCount + 1U) << line;  // event, then one cell per mode
    int ev = 0;
    for (int e = 1; e < kEventCount; ++e) {
      if (c[0] == to_string(static_cast<Event>(e))) ev = e;
    }
    ASSERT_NE(ev, 0) << "unknown event row: " << c[0];
    for (std::size_t m = 0; m < kModeCount; ++m) {
      EXPECT_EQ(c[m + 1], expected_cell(static_cast<Mode>(m), static_cast<Event>(ev)))
          << "event " << c[0] << ", mode " << protocol::to_string(static_cast<Mode>(m));
    }
    ++rows;
  }
  EXPECT_EQ(rows, kEventCount - 1);
}

TEST(ModeMachine, NothingMovesFromOffOrFault) {
  for (Mode m : {Mode::kOff, Mode::kFault}) {
    for (Event e : {Event::kHome, Event::kWorkspaceView, Event::kFollow, Event::kMoveJoint,
                    Event::kMoveCartesian}) {
      EXPECT_FALSE(transition(m, e).allowed) << protocol::to_string(m) << " " << to_string(e);
    }
  }
}

TEST(ModeMachine, ShutdownAlwaysAcceptedAndEndsOffOrStopping) {
  for (std::uint8_t m = 0; m < kModeCount; ++m) {
    const Transition t = transition(static_cast<Mode>(m), Event::kShutdown);
    ASSERT_TRUE(t.allowed);
    EXPECT_TRUE(t.next == Mode::kOff || t.next == Mode::kStopping);
  }
}

TEST(ModeMachine, StopNeverStartsMotion) {
  for (std::uint8_t m = 0; m < kModeCount; ++m) {
    const Transition t = transition(static_cast<Mode>(m), Event::kStop);
    if (!t.allowed) continue;
    EXPECT_TRUE(t.next == Mode::kStopping || t.next == static_cast<Mode>(m))
        << protocol::to_string(static_cast<Mode>(m));
  }
}

TEST(ModeMachine, QueriesNeverChangeTheMode) {
  for (std::uint8_t m = 0; m < kModeCount; ++m) {
    for (Event e : {Event::kGetState, Event::kSetPort}) {
      const Transition t = transition(static_cast<Mode>(m), e);
      ASSERT_TRUE(t.allowed);
      EXPECT_EQ(t.next, static_cast<Mode>(m));
    }
  }
}

TEST(ModeMachine, FaultDisableFromAnyPoweredModeEndsInFault) {
  for (Mode m : {Mode::kEnabling, Mode::kIdle, Mode::kHoming, Mode::kMoving, Mode::kFollowing,
                 Mode::kHolding, Mode::kStopping}) {
    const Transition t = transition(m, Event::kFaultDisable);
    ASSERT_TRUE(t.allowed);
    EXPECT_EQ(t.next, Mode::kFault);
  }
}

TEST(ModeMachine, MarkerLostHoldsAndResumes) {
  EXPECT_EQ(transition(Mode::kFollowing, Event::kTargetLost).next, Mode::kHolding);
  EXPECT_EQ(transition(Mode::kHolding, Event::kTargetBack).next, Mode::kFollowing);
  EXPECT_FALSE(transition(Mode::kIdle, Event::kTargetBack).allowed);
}

TEST(ModeMachine, FaultResetFromFaultGoesOffNotMoving) {
  const Transition t = transition(Mode::kFault, Event::kFaultReset);
  ASSERT_TRUE(t.allowed);
  EXPECT_EQ(t.next, Mode::kOff);
  EXPECT_EQ(transition(Mode::kFault, Event::kFollow).refusal, Reason::kFaultActive);
}

TEST(ModeMachine, OutOfTableEventsRefused) {
  EXPECT_EQ(transition(Mode::kIdle, static_cast<Event>(0)).refusal, Reason::kUnknownCommand);
  EXPECT_EQ(transition(Mode::kIdle, static_cast<Event>(200)).refusal, Reason::kUnknownCommand);
  EXPECT_FALSE(transition(static_cast<Mode>(42), Event::kStop).allowed);
}

}  // namespace
}  // namespace sonoservo::fw
