// `sonoservo console`'s pure parts: the menu grammar, the plain-word sentences, the accuracy
// test's poses and statistics. The console against a real controller: integration/console_test.sh.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cli/console_accuracy.hpp"
#include "cli/console_text.hpp"

namespace sonoservo::host {
namespace {

using protocol::FaultCode;

ConsoleCommand parse_ok(const std::string& line) {
  ConsoleCommand c;
  std::string error;
  EXPECT_EQ(parse_command(line, c, error), ParseStatus::kOk) << line << ": " << error;
  return c;
}

std::string parse_error(const std::string& line) {
  ConsoleCommand c;
  std::string error;
  EXPECT_EQ(parse_command(line, c, error), ParseStatus::kError) << line;
  return error;
}

TEST(ConsoleParse, MenuKeysFollowTheReport) {
  EXPECT_EQ(parse_ok("0").action, Action::kQuit);
  EXPECT_EQ(parse_ok("1").action, Action::kHome);
  EXPECT_EQ(parse_ok("2").action, Action::kWorkspaceView);
  EXPECT_EQ(parse_ok("3").action, Action::kFollow);
  EXPECT_EQ(parse_ok("4").action, Action::kStartup);
  EXPECT_EQ(parse_ok("5").action, Action::kShutdown);
  EXPECT_EQ(parse_ok("6").action, Action::kStop);
  EXPECT_EQ(parse_ok("7").action, Action::kGetPosition);
  EXPECT_EQ(parse_ok("8 1 2 3").action, Action::kMoveCartesian);
  EXPECT_EQ(parse_ok("9").action, Action::kAccuracyTest);
}

TEST(ConsoleParse, NamesAliasesAndProtocolNames) {
  EXPECT_EQ(parse_ok("  Workspace-View ").action, Action::kWorkspaceView);
  EXPECT_EQ(parse_ok("fault-reset").action, Action::kFaultReset);
  EXPECT_EQ(parse_ok("get-state").action, Action::kGetPosition);
  EXPECT_EQ(parse_ok("set-port 1 2 3 150").action, Action::kSetPort);
  EXPECT_EQ(parse_ok("q").action, Action::kQuit);
  EXPECT_EQ(parse_ok("status # comment").action, Action::kStatus);
}

TEST(ConsoleParse, Arguments) {
  const auto c = parse_ok("move 10, -20.5 +1e2");
  ASSERT_EQ(c.args.size(), 3U);
  EXPECT_FLOAT_EQ(c.args[1], -20.5F);
  EXPECT_FLOAT_EQ(c.args[2], 100.F);
  EXPECT_EQ(parse_ok("joints 1 2 3 4 5").args.size(), 5U);
  EXPECT_EQ(parse_ok("move 1 2 3 1 0 0 0").args.size(), 7U);
  // A bare "move" is accepted: the console asks for the numbers.
  EXPECT_TRUE(parse_ok("move").args.empty());
  EXPECT_TRUE(needs_arguments(Action::kMoveCartesian));
  EXPECT_FALSE(needs_arguments(Action::kHome));
}

TEST(ConsoleParse, Errors) {
  EXPECT_NE(parse_error("frobnicate").find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_NE(parse_error("move 1 2").find("move takes X Y Z"), std::string::npos);
  EXPECT_NE(parse_error("move 1 2 3 4").find("move takes"), std::string::npos);
  EXPECT_NE(parse_error("move nan 0 0").find("not a finite number"), std::string::npos);
  EXPECT_NE(parse_error("move inf 0 0").find("not a finite number"), std::string::npos);
  EXPECT_NE(parse_error("move 1x 0 0").find("'1x'"), std::string::npos);
  EXPECT_NE(parse_error("home 3").find("takes no arguments"), std::string::npos);
  EXPECT_NE(parse_error("accuracy 2.5").find("whole number"), std::string::npos);
  EXPECT_NE(parse_error("accuracy 6 0").find("radius"), std::string::npos);
  EXPECT_NE(parse_error("joints 1 2 3 4 5 6 7 8 9").find("joints takes"), std::string::npos);
  EXPECT_NE(parse_error("wait -1").find("wait takes"), std::string::npos);
  ConsoleCommand c;
  std::string error;
  EXPECT_EQ(parse_command("   # only a comment", c, error), ParseStatus::kEmpty);
  EXPECT_EQ(parse_command("", c, error), ParseStatus::kEmpty);
}

TEST(ConsoleText, FaultsInPlainWords) {
  protocol::FaultEvent e;
  e.code = FaultCode::kLinkLost;
  e.reaction = protocol::Reaction::kHold;
  EXPECT_EQ(fault_event_sentence(e), "fault raised: host link lost (hold)");
  e.raised = false;
  EXPECT_EQ(fault_event_sentence(e), "fault cleared: host link lost");
  e.raised = true;
  e.code = FaultCode::kFollowingError;
  e.joint = 1;
  e.reaction = protocol::Reaction::kControlledStop;
  EXPECT_EQ(fault_event_sentence(e),
            "fault raised: a joint lags too far behind its setpoint on joint 2 (controlled stop)");
  EXPECT_EQ(fault_list(0), "none");
  EXPECT_EQ(fault_list((1U << 0) | (1U << 4)), "host link lost, outside the workspace");
  EXPECT_EQ(refusal_sentence(protocol::Reason::kOutsideWorkspace),
            "refused: the target lies outside the workspace");
  for (std::uint8_t f = 0; f < protocol::kFaultCodeCount; ++f) {
    EXPECT_STRNE(fault_words(static_cast<FaultCode>(f)), "unknown fault");
  }
}

TEST(ConsoleText, MenuListsEveryAction) {
  const std::string m = menu_text();
  for (const char* w : {"quit", "home", "view", "follow", "startup", "shutdown", "stop", "pos",
                        "move X Y Z", "accuracy", "joints", "port", "reset", "status", "help"}) {
    EXPECT_NE(m.find(w), std::string::npos) << w;
  }
}

TEST(ConsoleAccuracy, PosesLieOnTheSphereAndInsideTheBox) {
  const Vec3 c{0.0, 0.0, 100.0};
  const auto poses = accuracy_poses(c, 14, 20.0);
  ASSERT_EQ(poses.size(), 14U);
  for (const auto& p : poses) EXPECT_NEAR(distance(p, c), 20.0, 1e-9);
  EXPECT_NEAR(poses[0][0], 20.0, 1e-12);  // +x first
  Box box;
  box.min = {-150.0, -150.0, 95.0};
  box.max = {150.0, 150.0, 250.0};
  for (const auto& p : accuracy_poses(c, 21, 20.0, box)) {
    EXPECT_GE(p[2], 95.0);
    EXPECT_LE(distance(p, c), 20.0 + 1e-9);
  }
}

TEST(ConsoleAccuracy, SummaryAndRepeatability) {
  std::vector<Visit> v;
  v.push_back({0, 0, {0, 0, 0}, {0.3, 0, 0}});
  v.push_back({0, 1, {0, 0, 0}, {0.1, 0, 0}});
  v.push_back({1, 0, {10, 0, 0}, {10, 0.2, 0}});
  v.push_back({1, 1, {10, 0, 0}, {10, 0.2, 0}});
  const auto s = summarise(v);
  EXPECT_EQ(s.visits, 4U);
  EXPECT_NEAR(s.mean_error_mm, (0.3 + 0.1 + 0.2 + 0.2) / 4, 1e-12);
  EXPECT_NEAR(s.max_error_mm, 0.3, 1e-12);
  EXPECT_NEAR(s.rms_error_mm, std::sqrt((0.09 + 0.01 + 0.04 + 0.04) / 4), 1e-12);
  // Distances to the barycentres: 0.1, 0.1 (pose 1), 0, 0 (pose 2): mean 0.05, sd 0.0577.
  EXPECT_NEAR(s.max_spread_mm, 0.1, 1e-12);
  EXPECT_NEAR(s.repeatability_mm, 0.05 + 3.0 * std::sqrt(0.01 / 3.0), 1e-9);
  const std::string r = accuracy_report(v, s, false);
  EXPECT_NE(r.find("robot-side positioning error"), std::string::npos);
  EXPECT_EQ(summarise({}).repeatability_mm, -1.0);
  EXPECT_EQ(summarise({v[0]}).repeatability_mm, -1.0);
}

}  // namespace
}  // namespace sonoservo::host
