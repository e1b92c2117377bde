// Console::accuracy: the menu's accuracy test against the controller (poses and statistics in
// console_accuracy.cpp).
#include <cmath>
#include <csignal>
#include <cstdio>

#include "cli/console_accuracy.hpp"
#include "cli/console_session.hpp"
#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::host {

using protocol::CommandCode;
using protocol::Mode;
using protocol::Reason;

namespace {

Vec3 tip_of(const protocol::State& st) {
  return {static_cast<double>(st.tip_position_mm[0]), static_cast<double>(st.tip_position_mm[1]),
          static_cast<double>(st.tip_position_mm[2])};
}

}  // namespace

bool Console::settle() {
  // At rest: every joint slower than 0.02 mm/s (or rad/s) in 5 STATE frames in a row.
  constexpr float kStill = 0.02F;
  int still = 0;
  std::uint64_t seen = s_.states;
  const std::int64_t t0 = session_now_ns();
  while (static_cast<double>(session_now_ns() - t0) / 1e9 < t_.settle_timeout_s) {
    pump();
    if (keys_ != nullptr && keys_->key_pressed()) return false;
    if (s_.states > seen) {
      seen = s_.states;
      bool moving = false;
      for (std::size_t i = 0; i < s_.state.n_joints && i < s_.state.joint_velocity.size(); ++i) {
        moving = moving || std::fabs(s_.state.joint_velocity[i]) > kStill;
      }
      still = moving ? 0 : still + 1;
      if (still >= 5) return true;
    }
    link_.wait(5);
  }
  return true;  // still creeping: measure anyway (the error shows it)
}

Outcome Console::accuracy(const ConsoleCommand& c) {
  const std::size_t n = c.args.size() > 0 ? static_cast<std::size_t>(c.args[0]) : 6;
  const double radius = c.args.size() > 1 ? static_cast<double>(c.args[1]) : 20.0;
  const std::size_t rounds = c.args.size() > 2 ? static_cast<std::size_t>(c.args[2]) : 2;
  if (!fresh_state()) return Outcome::kFailed;
  if (s_.state.mode != Mode::kIdle) {
    std::fprintf(stderr, "accuracy: the robot must be idle (startup and home first): %s\n",
                 mode_line().c_str());
    return Outcome::kFailed;
  }
  const Vec3 centre = tip_of(s_.state);
  std::vector<Vec3> poses = accuracy_poses(centre, n, radius);
  std::printf(
      "accuracy test: %zu poses within %.1f mm of (%.3f, %.3f, %.3f) mm, %zu round%s; no tracker "
      "is connected, so the reached positions are the robot's encoders\n",
      n, radius, centre[0], centre[1], centre[2], rounds, rounds == 1 ? "" : "s");
  if (keys_ != nullptr && keys_->is_tty()) std::printf("press any key to stop the test\n");
  std::fflush(stdout);
  KeyScope keys(keys_ != nullptr && keys_->is_tty() ? keys_ : nullptr);
  std::vector<Visit> visits;
  visits.reserve(n * rounds);
  std::vector<bool> skipped(poses.size(), false);
  auto stopped = [this, &visits] {
    if (last_signal() == SIGINT) clear_interrupt();
    std::fprintf(stderr, "accuracy: stopped by the operator after %zu visits\n", visits.size());
    return Outcome::kFailed;
  };
  for (std::size_t round = 0; round < rounds; ++round) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (skipped[i]) continue;
      // A pose the controller refuses as outside the workspace or the joint limits is pulled
      // halfway toward the start point, up to three times, then skipped.
      std::optional<Reason> r;
      for (int shrink = 0; shrink < 4; ++shrink) {
        const std::array<float, 3> a{static_cast<float>(poses[i][0]),
                                     static_cast<float>(poses[i][1]),
                                     static_cast<float>(poses[i][2])};
        r = send(CommandCode::kMoveCartesian, a);
        if (!r || (*r != Reason::kOutsideWorkspace && *r != Reason::kJointLimit)) break;
        for (std::size_t k = 0; k < 3; ++k) poses[i][k] = centre[k] + (poses[i][k] - centre[k]) / 2;
      }
      if (!r) {
        std::fprintf(stderr, "accuracy: the controller did not answer a move within 1 s\n");
        return link_ok() ? Outcome::kFailed : Outcome::kLinkLost;
      }
      if (*r == Reason::kOutsideWorkspace || *r == Reason::kJointLimit) {
        std::printf("  pose %zu: %s, skipped\n", i + 1, protocol::explain(*r));
        skipped[i] = true;
        continue;
      }
      if (*r != Reason::kNone) {
        std::fprintf(stderr, "accuracy: %s\n", refusal_sentence(*r).c_str());
        return Outcome::kFailed;
      }
      const Motion m = wait_motion("accuracy", false);
      if (m == Motion::kStopped) return stopped();
      if (m == Motion::kLinkLost) return Outcome::kLinkLost;
      if (m != Motion::kDone) {
        std::fprintf(stderr, "accuracy: move to pose %zu ended early: %s\n", i + 1,
                     mode_line().c_str());
        return Outcome::kFailed;
      }
      if (!settle()) {
        stop_now("key pressed");
        return stopped();
      }
      Visit v{i, round, poses[i], tip_of(s_.state)};
      std::printf("  pose %zu/%zu round %zu: error %.4f mm\n", i + 1, poses.size(), round + 1,
                  distance(v.reached, v.commanded));
      std::fflush(stdout);
      visits.push_back(v);
    }
  }
  // Back to where the test began.
  const std::array<float, 3> home{static_cast<float>(centre[0]), static_cast<float>(centre[1]),
                                  static_cast<float>(centre[2])};
  if (command_ok(CommandCode::kMoveCartesian, home)) {
    const Motion m = wait_motion("accuracy", false);
    if (m == Motion::kStopped) return stopped();
  }
  const AccuracySummary sum = summarise(visits);
  std::printf("%s", accuracy_report(visits, sum, false).c_str());
  if (visits.empty()) {
    std::fprintf(stderr, "accuracy: no pose could be visited\n");
    return Outcome::kFailed;
  }
  return Outcome::kOk;
}

}  // namespace sonoservo::host
