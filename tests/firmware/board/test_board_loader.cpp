// Board files: the shipped boards load with the values they state, and malformed boards are
// refused with FILE:LINE:COLUMN: FIELD.PATH in the message.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "board/board.hpp"
#include "board/board_loader.hpp"

namespace sonoservo::fw {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.141592653589793;
constexpr std::int64_t kMs = 1'000'000;

std::string board_path(const std::string& name) {
  return std::string(SONOSERVO_BOARDS_DIR) + "/" + name;
}

Board load_ok(const std::string& name) {
  Board b;
  std::string error;
  EXPECT_TRUE(load_board(board_path(name), b, error)) << error;
  return b;
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers (the conventions the board files state; independent of the kinematics
// module, which is checked against them elsewhere).

/// Standard DH, T = Rz(θ) Tz(d) Tx(a) Rx(α).
Eigen::Isometry3d dh(const DhLink& l, double q) {
  const double theta = l.theta_rad + (l.type == JointType::kRevolute ? q : 0.0);
  const double d = l.d_mm + (l.type == JointType::kPrismatic ? q : 0.0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0, 0, d));
  t.translate(Eigen::Vector3d(l.a_mm, 0, 0));
  t.rotate(Eigen::AngleAxisd(l.alpha_rad, Eigen::Vector3d::UnitX()));
  return t;
}

Eigen::Vector3d dh_tool(const Board& b, const JointVector& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < b.n_joints; ++i) {
    t = t * dh(b.kinematics.dh[i], q(static_cast<Eigen::Index>(i)));
  }
  return t * b.kinematics.tool_mm;
}

/// The PHANToM convention stated in boards/phantom_premium_1_5.yaml.
Eigen::Vector3d phantom_wrist(const Board& b, const JointVector& q) {
  const double l1 = b.kinematics.l1_mm;
  const double l2 = b.kinematics.l2_mm;
  const double r = l1 * std::cos(q(1)) + l2 * std::sin(q(2));
  return b.kinematics.base_offset_mm + Eigen::Vector3d(std::sin(q(0)) * r,
                                                       l1 * std::sin(q(1)) - l2 * std::cos(q(2)),
                                                       std::cos(q(0)) * r);
}

bool in_box(const Workspace& w, const Eigen::Vector3d& p) {
  return (p.array() >= w.box_min_mm.array()).all() && (p.array() <= w.box_max_mm.array()).all();
}

// ---------------------------------------------------------------------------------------------
// Shipped boards.

TEST(ShippedBoards, Sim3) {
  const Board b = load_ok("sim3.yaml");
  EXPECT_EQ(b.name, "sim3");
  EXPECT_EQ(b.id, 1U);
  EXPECT_EQ(b.bus, BusType::kSim);
  EXPECT_EQ(b.period_ns, 1 * kMs);
  ASSERT_EQ(b.n_joints, 3U);
  EXPECT_TRUE(b.has_sim);
  EXPECT_EQ(b.kinematics.type, KinematicsType::kCartesian3);
  EXPECT_EQ(b.kinematics.n_joints, 3U);
  const char* names[] = {"x", "y", "z"};
  for (std::size_t i = 0; i < 3; ++i) {
    const JointConfig& j = b.joints[i];
    EXPECT_EQ(j.name, names[i]);
    EXPECT_EQ(j.type, JointType::kPrismatic);
    EXPECT_EQ(j.drive_mode, DriveMode::kPosition);
    EXPECT_EQ(j.bus_node_id, i + 1);
    EXPECT_EQ(j.encoder_counts_per_rev, 4096U);
    EXPECT_NEAR(j.encoder_step(), 5.0 / 4096.0, 1e-12);  // 5 mm lead, 4096 counts
    EXPECT_NEAR(j.sim.encoder_quantum, 5.0 / 4096.0, 1e-12);
    EXPECT_DOUBLE_EQ(j.following_error_max, 2.0);
    EXPECT_DOUBLE_EQ(j.sim.coulomb, 4.0);
    EXPECT_DOUBLE_EQ(j.sim.stiction, 5.0);
    EXPECT_DOUBLE_EQ(j.sim.position_loop_hz, 40.0);
    EXPECT_DOUBLE_EQ(b.kinematics.range[i].min, j.range.min);
    EXPECT_DOUBLE_EQ(b.kinematics.range[i].max, j.range.max);
  }
  EXPECT_DOUBLE_EQ(b.joints[0].range.min, -160.0);
  EXPECT_DOUBLE_EQ(b.joints[2].range.max, 260.0);
  EXPECT_DOUBLE_EQ(b.joints[2].velocity_max, 150.0);
  EXPECT_DOUBLE_EQ(b.joints[0].sim.inertia, 2.0);
  EXPECT_DOUBLE_EQ(b.joints[0].sim.effort_max, 250.0);
  EXPECT_DOUBLE_EQ(b.joints[0].sim.end_stop_margin, 0.05 * 320.0);  // default: 5 % of the span
  EXPECT_EQ(b.workspace.shape, WorkspaceShape::kBox);
  EXPECT_EQ(b.workspace.box_min_mm, Eigen::Vector3d(-150, -150, 20));
  EXPECT_EQ(b.workspace.box_max_mm, Eigen::Vector3d(150, 150, 250));
  EXPECT_EQ(b.workspace_reaction, WorkspaceReaction::kHold);
  EXPECT_FALSE(b.port.enabled);
  EXPECT_EQ(b.home.head<3>(), Eigen::Vector3d(0, 0, 100));
  EXPECT_EQ(b.view.head<3>(), Eigen::Vector3d(0, -50, 150));
  EXPECT_TRUE(b.home.tail(5).isZero());
  EXPECT_DOUBLE_EQ(b.path.v_max_mm_s, 80.0);
  EXPECT_DOUBLE_EQ(b.path.a_max_mm_s2, 1000.0);
  EXPECT_DOUBLE_EQ(b.path.j_max_mm_s3, 10000.0);
  EXPECT_DOUBLE_EQ(b.safety.cartesian_speed_max_mm_s, 120.0);
  EXPECT_DOUBLE_EQ(b.safety.goal_step_max_mm, 50.0);
  EXPECT_DOUBLE_EQ(b.safety.force_threshold_n, 0.0);
  EXPECT_EQ(b.watchdogs.host_hold_ns, 100 * kMs);
  EXPECT_EQ(b.watchdogs.host_stop_ns, 500 * kMs);
  EXPECT_EQ(b.watchdogs.goal_stale_ns, 500 * kMs);
  EXPECT_EQ(b.watchdogs.drive_heartbeat_ns, 20 * kMs);
  EXPECT_EQ(b.overrun.max_consecutive, 3U);
  EXPECT_TRUE(in_box(b.workspace, b.home.head<3>()));
  EXPECT_TRUE(in_box(b.workspace, b.view.head<3>()));
}

TEST(ShippedBoards, PhantomPremium15) {
  const Board b = load_ok("phantom_premium_1_5.yaml");
  EXPECT_EQ(b.name, "phantom_premium_1_5");
  EXPECT_EQ(b.id, 2U);
  EXPECT_EQ(b.period_ns, 1 * kMs);  // paper: 1 kHz
  ASSERT_EQ(b.n_joints, 3U);
  EXPECT_EQ(b.kinematics.type, KinematicsType::kPhantomPremium15);
  EXPECT_DOUBLE_EQ(b.kinematics.l1_mm, 209.55);
  EXPECT_DOUBLE_EQ(b.kinematics.l2_mm, 209.55);
  EXPECT_EQ(b.kinematics.base_offset_mm, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < 3; ++i) {
    const JointConfig& j = b.joints[i];
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_EQ(j.drive_mode, DriveMode::kTorque);
    EXPECT_DOUBLE_EQ(j.gains.kp, 80.0);
    EXPECT_DOUBLE_EQ(j.effort_max, 1.0);
    EXPECT_DOUBLE_EQ(j.sim.effort_max, 1.8);
    EXPECT_DOUBLE_EQ(j.gains.ff_viscous, 0.0);       // absent: zero
    EXPECT_DOUBLE_EQ(j.sim.position_loop_hz, 30.0);  // absent: default
  }
  EXPECT_EQ(b.joints[0].name, "base");
  EXPECT_DOUBLE_EQ(b.joints[0].gains.kd, 0.9);
  EXPECT_DOUBLE_EQ(b.joints[1].gains.kd, 0.7);
  EXPECT_DOUBLE_EQ(b.joints[1].gains.ff_coulomb, 0.008);
  EXPECT_DOUBLE_EQ(b.joints[2].range.min, -0.6);
  EXPECT_DOUBLE_EQ(b.joints[1].gear_ratio, 13.3);
  // Encoder at the joint ≈ 0.025 mm at the tip (datasheet ~0.03 mm).
  EXPECT_NEAR(b.joints[1].encoder_step() * 209.55, 0.025, 0.003);
  EXPECT_TRUE(b.port.enabled);
  EXPECT_EQ(b.port.position_mm, Eigen::Vector3d(0, -380, 300));
  EXPECT_DOUBLE_EQ(b.port.instrument_length_mm, 350.0);
  EXPECT_EQ(b.watchdogs.goal_stale_ns, 1500 * kMs);
  EXPECT_EQ(b.watchdogs.drive_heartbeat_ns, 10 * kMs);
  EXPECT_DOUBLE_EQ(b.path.v_max_mm_s, 20.0);
  EXPECT_DOUBLE_EQ(b.safety.goal_step_max_mm, 25.0);

  // Geometry in the file's stated convention: home and view wrist inside the box, and the
  // instrument reaches through the port from every corner of the box.
  const Eigen::Vector3d home = phantom_wrist(b, b.home);
  EXPECT_NEAR(home.y(), -209.55, 1e-9);
  EXPECT_NEAR(home.z(), 209.55, 1e-9);
  EXPECT_TRUE(in_box(b.workspace, home));
  EXPECT_TRUE(in_box(b.workspace, phantom_wrist(b, b.view)));
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(
        (c & 1) != 0 ? b.workspace.box_max_mm.x() : b.workspace.box_min_mm.x(),
        (c & 2) != 0 ? b.workspace.box_max_mm.y() : b.workspace.box_min_mm.y(),
        (c & 4) != 0 ? b.workspace.box_max_mm.z() : b.workspace.box_min_mm.z());
    const double to_port = (corner - b.port.position_mm).norm();
    EXPECT_GT(to_port, 50.0) << c;
    EXPECT_LT(to_port, b.port.instrument_length_mm - 40.0) << c;
  }
}

TEST(ShippedBoards, Arm5) {
  const Board b = load_ok("arm5.yaml");
  EXPECT_EQ(b.name, "arm5");
  EXPECT_EQ(b.bus, BusType::kCanopen);
  ASSERT_EQ(b.n_joints, 5U);
  EXPECT_EQ(b.kinematics.type, KinematicsType::kArm5);
  const JointType want[] = {JointType::kRevolute, JointType::kRevolute, JointType::kPrismatic,
                            JointType::kRevolute, JointType::kRevolute};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(b.joints[i].type, want[i]) << i;
    EXPECT_EQ(b.kinematics.dh[i].type, want[i]) << i;
    EXPECT_EQ(b.joints[i].drive_mode, DriveMode::kPosition) << i;
    EXPECT_EQ(b.joints[i].bus_node_id, i + 1);
  }
  EXPECT_DOUBLE_EQ(b.kinematics.dh[0].a_mm, 400.0);
  EXPECT_DOUBLE_EQ(b.kinematics.dh[0].d_mm, 750.0);
  EXPECT_DOUBLE_EQ(b.kinematics.dh[1].a_mm, 300.0);
  EXPECT_DOUBLE_EQ(b.kinematics.dh[2].alpha_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(b.kinematics.dh[3].theta_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(b.kinematics.dh[4].alpha_rad, -kPi / 2);
  EXPECT_EQ(b.kinematics.tool_mm, Eigen::Vector3d(0, 0, 270));
  EXPECT_DOUBLE_EQ(b.joints[2].range.min, -250.0);  // report: 250 mm along z
  EXPECT_DOUBLE_EQ(b.joints[2].range.max, 0.0);
  EXPECT_NEAR(b.joints[2].encoder_step(), 10.0 / 4096.0, 1e-12);
  EXPECT_EQ(b.joints[4].name, "tilt");
  EXPECT_EQ(b.workspace_reaction, WorkspaceReaction::kViewPose);
  EXPECT_DOUBLE_EQ(b.safety.force_threshold_n, 40.0);
  EXPECT_FALSE(b.port.enabled);
  EXPECT_DOUBLE_EQ(b.view(2), -80.0);

  // The decoupled wrist the closed-form IK needs: joints 4 and 5 meet at frame 3's origin, both
  // twisted (sin α4 · sin α5 ≠ 0), the tool on the probe axis.
  for (std::size_t i = 3; i < 5; ++i) {
    EXPECT_EQ(b.kinematics.dh[i].a_mm, 0.0);
    EXPECT_EQ(b.kinematics.dh[i].d_mm, 0.0);
    EXPECT_GT(std::abs(std::sin(b.kinematics.dh[i].alpha_rad)), 0.5);
  }
  EXPECT_EQ(b.kinematics.dh[2].a_mm, 0.0);

  // DH as the file states: q = 0 stretches the arm along +x with the probe pointing down.
  const Eigen::Vector3d stretched = dh_tool(b, JointVector::Zero());
  EXPECT_NEAR((stretched - Eigen::Vector3d(700, 0, 480)).norm(), 0.0, 1e-9);
  const Eigen::Vector3d home = dh_tool(b, b.home);
  const Eigen::Vector3d view = dh_tool(b, b.view);
  EXPECT_NEAR((home - Eigen::Vector3d(577.7, -56.5, 460.0)).norm(), 0.0, 0.1);
  EXPECT_NEAR((view - Eigen::Vector3d(614.3, -47.9, 400.0)).norm(), 0.0, 0.1);
  EXPECT_TRUE(in_box(b.workspace, home));
  EXPECT_TRUE(in_box(b.workspace, view));
  // Joint 4 pitches about y (the probe tilts toward −x), joint 5 tilts it toward +y; the tip
  // stays 270 mm from the wrist centre (700, 0, 750).
  const Eigen::Vector3d wrist(700, 0, 750);
  JointVector q = JointVector::Zero();
  q(3) = 0.5;
  const Eigen::Vector3d pitched = dh_tool(b, q);
  EXPECT_NEAR(pitched.y(), 0.0, 1e-9);
  EXPECT_LT(pitched.x(), 700.0);
  EXPECT_NEAR((pitched - wrist).norm(), 270.0, 1e-9);
  q(3) = 0.0;
  q(4) = 0.5;
  const Eigen::Vector3d tilted = dh_tool(b, q);
  EXPECT_NEAR(tilted.x(), 700.0, 1e-9);
  EXPECT_GT(tilted.y(), 0.0);
  EXPECT_NEAR((tilted - wrist).norm(), 270.0, 1e-9);
}

TEST(ShippedBoards, MissingFileIsReported) {
  Board b;
  std::string error;
  EXPECT_FALSE(load_board(board_path("no_such_board.yaml"), b, error));
  EXPECT_EQ(error, board_path("no_such_board.yaml") + ": cannot open the file");
}

// ---------------------------------------------------------------------------------------------
// Malformed boards, each a variation of one valid base (line numbers below refer to it).

constexpr std::string_view kBase =
    "name: t\n"                                                                          // 1
    "id: 7\n"                                                                            // 2
    "bus: sim\n"                                                                         // 3
    "kinematics:\n"                                                                      // 4
    "  type: cartesian3\n"                                                               // 5
    "joints:\n"                                                                          // 6
    "  - name: x\n"                                                                      // 7
    "    type: prismatic\n"                                                              // 8
    "    range: {min: -100, max: 100}\n"                                                 // 9
    "    limits: {velocity: 100, acceleration: 1000, effort: 50, following_error: 1}\n"  // 10
    "    gear_ratio: 1.0\n"                                                              // 11
    "    encoder_counts_per_rev: 1000\n"                                                 // 12
    "    node_id: 1\n"                                                                   // 13
    "    drive: {mode: position}\n"                                                      // 14
    "    sim: {inertia: 1.0}\n"                                                          // 15
    "  - name: y\n"                                                                      // 16
    "    type: prismatic\n"                                                              // 17
    "    range: {min: -100, max: 100}\n"                                                 // 18
    "    limits:\n"                                                                      // 19
    "      velocity: 100\n"                                                              // 20
    "      acceleration: 1000\n"                                                         // 21
    "      effort: 50\n"                                                                 // 22
    "      following_error: 1\n"                                                         // 23
    "    gear_ratio: 1.0\n"                                                              // 24
    "    encoder_counts_per_rev: 1000\n"                                                 // 25
    "    node_id: 2\n"                                                                   // 26
    "    drive: {mode: torque, kp: 10, kd: 1}\n"                                         // 27
    "    sim: {inertia: 1.0}\n"                                                          // 28
    "  - name: z\n"                                                                      // 29
    "    type: prismatic\n"                                                              // 30
    "    range: {min: 0, max: 200}\n"                                                    // 31
    "    limits: {velocity: 100, acceleration: 1000, effort: 50, following_error: 1}\n"  // 32
    "    gear_ratio: 1.0\n"                                                              // 33
    "    encoder_counts_per_rev: 1000\n"                                                 // 34
    "    node_id: 3\n"                                                                   // 35
    "    drive: {mode: position}\n"                                                      // 36
    "    sim: {inertia: 1.0}\n"                                                          // 37
    "workspace:\n"                                                                       // 38
    "  shape: box\n"                                                                     // 39
    "  min_mm: [-90, -90, 10]\n"                                                         // 40
    "  max_mm: [90, 90, 190]\n"                                                          // 41
    "  reaction: hold\n"                                                                 // 42
    "poses:\n"                                                                           // 43
    "  home: [0, 0, 100]\n"                                                              // 44
    "  view: [0, 0, 150]\n"                                                              // 45
    "path: {v_max_mm_s: 50, a_max_mm_s2: 500, j_max_mm_s3: 5000}\n"                      // 46
    "safety:\n"                                                                          // 47
    "  cartesian_speed_max_mm_s: 100\n"                                                  // 48
    "  goal_step_max_mm: 20\n";                                                          // 49

/// kBase with the first occurrence of `from` replaced by `to` (`from` must occur).
std::string edit(std::string_view from, std::string_view to,
                 std::string base = std::string(kBase)) {
  const std::size_t at = base.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "not in the base board: " << from;
    return base;
  }
  return base.replace(at, from.size(), to);
}

class BoardFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("sonoservo_board_") + info->name() + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Writes `text` to a file in the temp dir; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  /// Loads `text` from a file; returns the error ("" if it loaded).
  std::string refuse(const std::string& text) const {
    const std::string path = write("board.yaml", text);
    Board b;
    std::string error;
    if (load_board(path, b, error)) return "";
    return error.substr(0, path.size()) == path ? error.substr(path.size())
                                                : "WRONG FILE: " + error;
  }

  fs::path dir_;
};

TEST_F(BoardFiles, BaseLoads) {
  Board b;
  std::string error;
  const std::string path = write("base.yaml", std::string(kBase));
  ASSERT_TRUE(load_board(path, b, error)) << error;
  EXPECT_EQ(b.n_joints, 3U);
  EXPECT_EQ(b.joints[1].drive_mode, DriveMode::kTorque);
  EXPECT_DOUBLE_EQ(b.joints[1].gains.kp, 10.0);
  // Defaults where the file says nothing.
  EXPECT_EQ(b.period_ns, 1 * kMs);
  EXPECT_EQ(b.watchdogs.host_hold_ns, 100 * kMs);
  EXPECT_EQ(b.watchdogs.host_stop_ns, 500 * kMs);
  EXPECT_EQ(b.overrun.max_consecutive, 3U);
  EXPECT_DOUBLE_EQ(b.joints[0].sim.encoder_quantum, 2.0 * kPi / 1000.0);  // from the encoder
  EXPECT_DOUBLE_EQ(b.joints[0].sim.effort_max, 50.0);                     // the joint's limit
  // The same text from memory.
  Board m;
  ASSERT_TRUE(load_board_from_string(std::string(kBase), "mem.yaml", m, error)) << error;
  EXPECT_EQ(m.joints[2].range.max, 200.0);
}

struct Case {
  const char* what;
  std::string text;
  std::string expected;  ///< error after the file name: ":LINE:COL: PATH: MESSAGE"
};

TEST_F(BoardFiles, MalformedBoardsRefusedWithPosition) {
  const std::vector<Case> cases = {
      {"missing field", edit("      velocity: 100\n", ""),
       ":19:5: joints[1].limits.velocity: required field missing"},
      {"missing top-level section",
       edit("safety:\n  cartesian_speed_max_mm_s: 100\n  goal_step_max_mm: 20\n", ""),
       ":1:1: safety: required field missing"},
      {"missing drive gain", edit("{mode: torque, kp: 10, kd: 1}", "{mode: torque, kd: 1}"),
       ":27:5: joints[1].drive.kp: required field missing"},
      {"wrong type: text for a number", edit("    gear_ratio: 1.0\n", "    gear_ratio: fast\n"),
       ":11:17: joints[0].gear_ratio: expected a number (got 'fast')"},
      {"wrong type: sequence for a number", edit("      effort: 50\n", "      effort: [50]\n"),
       ":22:15: joints[1].limits.effort: expected a number (got a sequence)"},
      {"wrong type: empty value", edit("      effort: 50\n", "      effort:\n"),
       ":22:7: joints[1].limits.effort: expected a number (got nothing)"},
      {"wrong type: fraction for an integer", edit("    node_id: 3\n", "    node_id: 2.5\n"),
       ":35:14: joints[2].node_id: expected an integer (got '2.5')"},
      {"wrong type: scalar for a sequence",
       edit("  home: [0, 0, 100]\n", "  home: [0, 0, 100]\n  view: 3\n",
            edit("  view: [0, 0, 150]\n", "")),
       ":45:9: poses.view: expected 3 joint values, one per joint (got '3')"},
      {"not finite", edit("      velocity: 100\n", "      velocity: .nan\n"),
       ":20:17: joints[1].limits.velocity: must be a finite number (got .nan)"},
      {"negative limit", edit("      velocity: 100\n", "      velocity: -3\n"),
       ":20:17: joints[1].limits.velocity: must be > 0 (got -3)"},
      {"zero limit", edit("path: {v_max_mm_s: 50,", "path: {v_max_mm_s: 0,"),
       ":46:20: path.v_max_mm_s: must be > 0 (got 0)"},
      {"min == max", edit("{min: 0, max: 200}", "{min: 200, max: 200}"),
       ":31:28: joints[2].range.max: must be > min (200) (got 200)"},
      {"min > max", edit("{min: 0, max: 200}", "{min: 10, max: -5}"),
       ":31:27: joints[2].range.max: must be > min (10) (got -5)"},
      {"unknown key, suggested", edit("      acceleration: 1000\n", "      acceleraton: 1000\n"),
       ":21:7: joints[1].limits.acceleraton: unknown key (did you mean 'acceleration'?)"},
      {"unknown top-level key", edit("poses:\n", "poses:\n  homme: [0, 0, 0]\n"),
       ":44:3: poses.homme: unknown key (did you mean 'home'?)"},
      {"unknown key, nothing near", edit("bus: sim\n", "bus: sim\ncolour: red\n"),
       ":4:1: colour: unknown key (known: name, id, bus, period_us, kinematics, joints, "
       "workspace, port, poses, path, safety, watchdogs, overrun, canopen, modbus)"},
      {"duplicate key", edit("id: 7\n", "id: 7\nid: 8\n"),
       ":3:1: id: duplicate key (first at line 2)"},
      {"bad choice, suggested", edit("  type: cartesian3\n", "  type: cartesain3\n"),
       ":5:9: kinematics.type: must be one of cartesian3, phantom_premium_1_5, arm5, serial_dh "
       "(got 'cartesain3') (did you mean 'cartesian3'?)"},
      {"gain on a position drive",
       edit("    drive: {mode: position}\n", "    drive: {mode: position, kp: 5}\n"),
       ":14:29: joints[0].drive.kp: not a field of a position drive (the drive closes its own "
       "loop) (known: mode)"},
      {"home outside range", edit("  home: [0, 0, 100]\n", "  home: [0, 0, 250]\n"),
       ":44:16: poses.home[2]: outside joints[2] (z) range [0, 200] (got 250)"},
      {"view outside range", edit("  view: [0, 0, 150]\n", "  view: [-101, 0, 150]\n"),
       ":45:10: poses.view[0]: outside joints[0] (x) range [-100, 100] (got -101)"},
      {"pose of the wrong length", edit("  home: [0, 0, 100]\n", "  home: [0, 0]\n"),
       ":44:9: poses.home: expected 3 joint values, one per joint (got a sequence of 2)"},
      {"joint count mismatch",
       edit("  - name: z\n    type: prismatic\n    range: {min: 0, max: 200}\n"
            "    limits: {velocity: 100, acceleration: 1000, effort: 50, following_error: 1}\n"
            "    gear_ratio: 1.0\n    encoder_counts_per_rev: 1000\n    node_id: 3\n"
            "    drive: {mode: position}\n    sim: {inertia: 1.0}\n",
            ""),
       ":6:1: joints: kinematics 'cartesian3' has 3 joints, the file lists 2"},
      {"joint type against the kinematics",
       edit("    type: prismatic\n    range: {min: -100, max: 100}\n"
            "    limits: {velocity: 100, acceleration: 1000, effort: 50, following_error: 1}\n",
            "    type: revolute\n    range: {min: -1, max: 1}\n"
            "    limits: {velocity: 1, acceleration: 10, effort: 50, following_error: 0.1}\n"),
       ":8:11: joints[0].type: the kinematics needs a prismatic joint here"},
      {"degrees for a revolute range",
       edit("    type: prismatic\n    range: {min: -100, max: 100}\n",
            "    type: revolute\n    range: {min: -100, max: 100}\n"),
       ":9:18: joints[0].range.min: must be in [-12.566371, 12.566371] rad (degrees instead of "
       "radians?) (got -100)"},
      {"metres for millimetres", edit("{min: 0, max: 200}", "{min: 0, max: 0.2}"),
       ":31:26: joints[2].range.max: range spans under 1 mm (metres instead of millimetres?)"},
      {"duplicate node id", edit("    node_id: 3\n", "    node_id: 1\n"),
       ":35:14: joints[2].node_id: joints[0] has node id 1 too"},
      {"duplicate joint name", edit("  - name: z\n", "  - name: x\n"),
       ":29:11: joints[2].name: joints[0] has this name too"},
      {"sim required on the sim bus",
       edit("    sim: {inertia: 1.0}\n  - name: y\n", "  - name: y\n"),
       ":7:5: joints[0].sim: required field missing (bus is sim)"},
      {"stiction below coulomb",
       edit("    sim: {inertia: 1.0}\n  - name: z\n",
            "    sim: {inertia: 1.0, coulomb: 2, stiction: 1}\n  - name: z\n"),
       ":28:47: joints[1].sim.stiction: must be >= coulomb (2) (got 1)"},
      {"bad workspace: box max < min",
       edit("  max_mm: [90, 90, 190]\n", "  max_mm: [90, -95, 190]\n"),
       ":41:16: workspace.max_mm[1]: must be > min_mm (-90) (got -95)"},
      {"bad workspace: box corner of two values",
       edit("  max_mm: [90, 90, 190]\n", "  max_mm: [90, 90]\n"),
       ":41:11: workspace.max_mm: expected a sequence of 3 numbers [x, y, z] (got a sequence of "
       "2)"},
      {"bad workspace: zero radius",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: cylinder\n  centre_mm: [0, 0]\n  radius_mm: 0\n  z_min_mm: 10\n  z_max_mm: "
            "190\n"),
       ":41:14: workspace.radius_mm: must be > 0 (got 0)"},
      {"bad workspace: cylinder z range",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: cylinder\n  centre_mm: [0, 0]\n  radius_mm: 50\n  z_min_mm: 10\n  z_max_mm: "
            "10\n"),
       ":43:13: workspace.z_max_mm: must be > z_min_mm (10) (got 10)"},
      {"bad workspace: box key on a cylinder",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: cylinder\n  min_mm: [-90, -90, 10]\n  radius_mm: 50\n"),
       ":40:3: workspace.min_mm: not a field of a cylinder workspace (did you mean "
       "'z_min_mm'?)"},
      {"box key on a cylinder, nothing near",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: cylinder\n  planes: []\n  radius_mm: 50\n"),
       ":40:3: workspace.planes: not a field of a cylinder workspace (known: shape, reaction, "
       "centre_mm, radius_mm, z_min_mm, z_max_mm)"},
      {"bad workspace: zero plane normal",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: polytope\n  planes:\n"
            "    - {normal: [1, 0, 0], offset_mm: 90}\n"
            "    - {normal: [-1, 0, 0], offset_mm: 90}\n"
            "    - {normal: [0, 0, 0], offset_mm: 90}\n"
            "    - {normal: [0, 0, 1], offset_mm: 190}\n"),
       ":43:16: workspace.planes[2].normal: normal must not be zero"},
      {"bad workspace: too few planes",
       edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
            "  shape: polytope\n  planes:\n    - {normal: [1, 0, 0], offset_mm: 90}\n"),
       ":41:5: workspace.planes: a bounded polytope needs at least 4 planes (got 1)"},
      {"bad reaction", edit("  reaction: hold\n", "  reaction: view-pose\n"),
       ":42:13: workspace.reaction: must be one of hold, view_pose (got 'view-pose') (did you "
       "mean 'view_pose'?)"},
      {"degrees for radians",
       edit("  type: cartesian3\n",
            "  type: serial_dh\n  dh:\n"
            "    - {a_mm: 0, alpha_rad: 0, d_mm: 0, theta_rad: 0}\n"
            "    - {a_mm: 0, alpha_rad: 90, d_mm: 0, theta_rad: 0}\n"
            "    - {a_mm: 0, alpha_rad: 0, d_mm: 0, theta_rad: 0}\n"),
       ":8:28: kinematics.dh[1].alpha_rad: must be in [-6.283185, 6.283185] rad (degrees "
       "instead of radians?) (got 90)"},
      {"path faster than the safety limit",
       edit("path: {v_max_mm_s: 50,", "path: {v_max_mm_s: 150,"),
       ":46:20: path.v_max_mm_s: must be <= safety.cartesian_speed_max_mm_s (100) (got 150)"},
      {"watchdog hold not before stop",
       edit("bus: sim\n", "bus: sim\nwatchdogs: {host_hold_ms: 500, host_stop_ms: 400}\n"),
       ":4:46: watchdogs.host_stop_ms: host_stop_ms (400) must be > host_hold_ms (500)"},
      {"period out of range", edit("bus: sim\n", "bus: sim\nperiod_us: 10\n"),
       ":4:12: period_us: must be in [100, 100000] (got 10)"},
      {"board id not an u32", edit("id: 7\n", "id: -1\n"),
       ":2:5: id: must be in [0, 4294967295] (got -1)"},
      {"name with a space", edit("name: t\n", "name: my robot\n"),
       ":1:7: name: only letters, digits, '_', '-' and '.' (got 'my robot')"},
      {"top level not a mapping", "- a\n- b\n",
       ":1:1: (top level): expected a mapping (got a sequence)"},
      {"empty file", "", ":1:1: (top level): the file is empty"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(refuse(c.text), c.expected) << c.what;
  }
}

TEST_F(BoardFiles, MalformedYamlGivesParserPosition) {
  // An unclosed flow mapping on line 9: the parser reads on and stops at line 10's colon.
  const std::string e1 =
      refuse(edit("    range: {min: -100, max: 100}\n", "    range: {min: -100, max: 100\n"));
  EXPECT_EQ(e1, ":10:11: malformed YAML: end of map flow not found");
  // A tab in the indentation / a stray key at the wrong depth.
  const std::string e2 = refuse(edit("    node_id: 2\n", "   node_id: 2\n"));
  EXPECT_EQ(e2.rfind(":26:", 0), 0U) << e2;
  EXPECT_NE(e2.find("malformed YAML: "), std::string::npos) << e2;
}

TEST_F(BoardFiles, TooManyJointsAndTooManyPlanes) {
  std::string joints;
  for (int i = 0; i < 9; ++i) {
    joints += "  - {name: j" + std::to_string(i) +
              ", type: prismatic, range: {min: 0, max: 10}, limits: {velocity: 1, acceleration: "
              "1, effort: 1, following_error: 1}, gear_ratio: 1, encoder_counts_per_rev: 1, "
              "node_id: " +
              std::to_string(i + 1) + ", drive: {mode: position}, sim: {inertia: 1}}\n";
  }
  const std::size_t from = kBase.find("  - name: x\n");
  const std::size_t to = kBase.find("workspace:\n");
  std::string text(kBase);
  text.replace(from, to - from, joints);
  EXPECT_EQ(refuse(text), ":15:5: joints[8]: at most 8 joints");

  std::string planes = "  shape: polytope\n  planes:\n";
  for (int i = 0; i < 33; ++i) planes += "    - {normal: [1, 0, 0], offset_mm: 90}\n";
  const std::string many =
      edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n", planes);
  EXPECT_EQ(refuse(many), ":41:5: workspace.planes: expected 4 to 32 entries (got 33)");
}

TEST_F(BoardFiles, RefusedBoardLeavesOutputUnchanged) {
  Board b;
  b.id = 12345;
  std::string error;
  const std::string path = write("bad.yaml", edit("      velocity: 100\n", "      velocity: -3\n"));
  EXPECT_FALSE(load_board(path, b, error));
  EXPECT_EQ(b.id, 12345U);
  EXPECT_EQ(error, path + ":20:17: joints[1].limits.velocity: must be > 0 (got -3)");
}

/// True when `error` reads "PATH:LINE:COLUMN: " with positive numbers.
bool positioned(const std::string& error, const std::string& path) {
  if (error.rfind(path + ":", 0) != 0) return false;
  std::size_t i = path.size() + 1;
  for (int field = 0; field < 2; ++field) {
    const std::size_t start = i;
    while (i < error.size() && error[i] >= '0' && error[i] <= '9') ++i;
    if (i == start || std::stol(error.substr(start, i - start)) < 1) return false;
    if (i >= error.size() || error[i] != ':') return false;
    ++i;
  }
  return error.compare(i, 1, " ") == 0;
}

// Damage each shipped board one line at a time, and cut it short at many points: every result
// either still loads (optional or commented lines) or is refused with FILE:LINE:COLUMN.
TEST_F(BoardFiles, DamagedShippedBoardsGivePositionedErrors) {
  for (const char* name : {"sim3.yaml", "phantom_premium_1_5.yaml", "arm5.yaml"}) {
    std::ifstream in(board_path(name));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    ASSERT_GT(lines.size(), 20U);
    std::string full;
    for (const std::string& l : lines) full += l + "\n";
    int refused = 0;
    for (std::size_t drop = 0; drop < lines.size(); ++drop) {
      std::string text;
      for (std::size_t i = 0; i < lines.size(); ++i) {
        if (i != drop) text += lines[i] + "\n";
      }
      const std::string path = write("damaged.yaml", text);
      Board b;
      std::string error;
      if (!load_board(path, b, error)) {
        ++refused;
        EXPECT_TRUE(positioned(error, path))
            << name << " without line " << drop + 1 << ": " << error;
      }
    }
    EXPECT_GT(refused, 40) << name;
    for (std::size_t cut = 0; cut < full.size(); cut += 41) {
      const std::string path = write("cut.yaml", full.substr(0, cut));
      Board b;
      std::string error;
      if (!load_board(path, b, error)) {
        EXPECT_TRUE(positioned(error, path)) << name << " cut at " << cut << ": " << error;
      }
    }
  }
}

TEST_F(BoardFiles, OptionalSectionsParsed) {
  const std::string text = edit("bus: sim\n",
                                "bus: sim\nperiod_us: 500\n"
                                "watchdogs: {host_hold_ms: 50, host_stop_ms: 250, goal_stale_ms: "
                                "300, drive_heartbeat_ms: 5}\n"
                                "overrun: {max_consecutive: 5}\n"
                                "port: {position_mm: [0, 0, 300], instrument_length_mm: 200}\n");
  Board b;
  std::string error;
  ASSERT_TRUE(load_board(write("opt.yaml", text), b, error)) << error;
  EXPECT_EQ(b.period_ns, 500'000);
  EXPECT_EQ(b.watchdogs.host_hold_ns, 50 * kMs);
  EXPECT_EQ(b.watchdogs.host_stop_ns, 250 * kMs);
  EXPECT_EQ(b.watchdogs.goal_stale_ns, 300 * kMs);
  EXPECT_EQ(b.watchdogs.drive_heartbeat_ns, 5 * kMs);
  EXPECT_EQ(b.overrun.max_consecutive, 5U);
  EXPECT_TRUE(b.port.enabled);
  EXPECT_EQ(b.port.position_mm, Eigen::Vector3d(0, 0, 300));
  EXPECT_DOUBLE_EQ(b.port.instrument_length_mm, 200.0);

  const std::string cyl = edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n",
                               "  shape: cylinder\n  centre_mm: [5, -5]\n  radius_mm: 80\n  "
                               "z_min_mm: 10\n  z_max_mm: 190\n");
  ASSERT_TRUE(load_board(write("cyl.yaml", cyl), b, error)) << error;
  EXPECT_EQ(b.workspace.shape, WorkspaceShape::kCylinder);
  EXPECT_EQ(b.workspace.centre_mm, Eigen::Vector3d(5, -5, 0));
  EXPECT_DOUBLE_EQ(b.workspace.radius_mm, 80.0);

  std::string planes = "  shape: polytope\n  planes:\n";
  for (int i = 0; i < 6; ++i) {
    planes += std::string("    - {normal: [") +
              (i / 2 == 0   ? (i % 2 ? "-1, 0, 0" : "1, 0, 0")
               : i / 2 == 1 ? (i % 2 ? "0, -1, 0" : "0, 1, 0")
                            : (i % 2 ? "0, 0, -1" : "0, 0, 1")) +
              "], offset_mm: " +
              (i == 4   ? "190"
               : i == 5 ? "-10"
                        : "90") +
              "}\n";
  }  // the cube of the base's box: x, y within ±90, z within 10 … 190 (home and view inside)
  ASSERT_TRUE(load_board(
      write("poly.yaml",
            edit("  shape: box\n  min_mm: [-90, -90, 10]\n  max_mm: [90, 90, 190]\n", planes)),
      b, error))
      << error;
  EXPECT_EQ(b.workspace.shape, WorkspaceShape::kPolytope);
  EXPECT_EQ(b.workspace.n_planes, 6U);
  EXPECT_EQ(b.workspace.normal[3], Eigen::Vector3d(0, -1, 0));
  EXPECT_DOUBLE_EQ(b.workspace.offset_mm[5], -10.0);
}

}  // namespace
}  // namespace sonoservo::fw
