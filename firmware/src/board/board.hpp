// Board description: everything the controller needs to know about one robot. Loaded once at
// start-up from a boards/*.yaml file (board_loader.hpp); afterwards plain data, fixed capacity,
// no allocation. Pure: no OS headers.
//
// Units. Joint values are in the joint's own unit: rad for revolute joints, mm for prismatic
// ones ("joint unit", ju below). Derived quantities follow: velocity ju/s, acceleration ju/s²,
// effort N·m (revolute) or N (prismatic). Cartesian lengths in mm, times in ns.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "kinematics/kinematics.hpp"
#include "motion/limits.hpp"
#include "safety/workspace.hpp"

namespace sonoservo::fw {

/// Fixed-capacity name (board and joint names; ASCII letters, digits, '_', '-', '.').
template <std::size_t Capacity>
struct FixedName {
  static constexpr std::size_t kCapacity = Capacity;
  std::array<char, Capacity> chars{};
  std::size_t size = 0;

  [[nodiscard]] std::string_view view() const { return {chars.data(), size}; }
  /// False (and unchanged) when `s` is longer than the capacity.
  bool assign(std::string_view s) {
    if (s.size() > Capacity) return false;
    chars = {};
    for (std::size_t i = 0; i < s.size(); ++i) chars[i] = s[i];
    size = s.size();
    return true;
  }
  friend bool operator==(const FixedName& a, std::string_view b) { return a.view() == b; }
};

using BoardName = FixedName<32>;

/// What carries the joint commands.
enum class BusType : std::uint8_t {
  kSim,      ///< in-process simulated joints (sim/sim_joints.hpp)
  kCanopen,  ///< CANopen CiA 402 drives
  kModbus,   ///< Modbus drives
};

/// How a drive is commanded each cycle.
enum class DriveMode : std::uint8_t {
  /// Torque/current mode: the controller closes the position loop itself,
  /// effort = kp·(q_ref − q) + kd·(q̇_ref − q̇) + ff_inertia·q̈_ref + ff_viscous·q̇_ref
  ///          + ff_coulomb·sign(q̇_ref).
  kTorque,
  /// Cyclic synchronous position: the drive closes the loop; the controller sends q_ref.
  kPosition,
  /// Cyclic synchronous velocity: the drive closes the velocity loop; the controller sends
  /// q̇_ref + kp·(q_ref − q) with kp [1/s] from the joint's gains.
  kVelocity,
};

/// Gains of a torque drive (unused for position drives).
struct DriveGains {
  double kp = 0.0;          ///< [N·m/rad] or [N/mm]
  double kd = 0.0;          ///< [N·m·s/rad] or [N·s/mm]
  double ff_inertia = 0.0;  ///< acceleration feedforward [kg·m²] or [kg] (N per m/s²)
  double ff_viscous = 0.0;  ///< [N·m·s/rad] or [N·s/mm]
  double ff_coulomb = 0.0;  ///< [N·m] or [N]
};

/// Plant parameters of one simulated joint (sim/sim_joints.hpp), joint side (reflected through
/// the gear).
struct SimJointParams {
  double inertia = 1e-3;           ///< rotor + load [kg·m²] (revolute) or mass [kg] (prismatic)
  double viscous = 0.0;            ///< [N·m·s/rad] or [N·s/mm]
  double coulomb = 0.0;            ///< kinetic friction [N·m] or [N]
  double stiction = 0.0;           ///< breakaway effort [N·m] or [N], ≥ coulomb
  double encoder_quantum = 0.0;    ///< measured-position step [ju]; 0: ideal encoder
  double effort_max = 1.0;         ///< motor saturation at the joint [N·m] or [N]
  double position_loop_hz = 30.0;  ///< position drives: bandwidth of the emulated drive loop
  double position_loop_damping = 1.0;  ///< and its damping ratio
  double end_stop_margin = 0.0;        ///< hard stops this far outside the joint range [ju]
};

struct JointConfig {
  FixedName<24> name;
  JointType type = JointType::kRevolute;
  JointRange range;                  ///< software limits [ju]
  double velocity_max = 1.0;         ///< [ju/s]
  double acceleration_max = 10.0;    ///< [ju/s²]
  double effort_max = 1.0;           ///< commanded effort limit [N·m] or [N]
  double following_error_max = 0.1;  ///< |q_ref − q| above this is a fault [ju]
  /// Transmission: motor angle per joint unit [rad/rad] (revolute) or [rad/mm] (prismatic,
  /// 2π/lead for a screw). Encoder step at the joint = 2π / (counts_per_rev · gear_ratio).
  double gear_ratio = 1.0;
  std::uint32_t encoder_counts_per_rev = 4096;  ///< motor-side counts per motor revolution
  DriveMode drive_mode = DriveMode::kTorque;
  DriveGains gains;  ///< torque drives only
  std::uint8_t bus_node_id = 1;
  SimJointParams sim;  ///< valid when Board::has_sim

  /// Joint-side encoder resolution [ju].
  [[nodiscard]] double encoder_step() const {
    constexpr double kTwoPi = 6.283185307179586;
    return kTwoPi / (static_cast<double>(encoder_counts_per_rev) * gear_ratio);
  }
};

/// What the controller does when a goal or the tool leaves the workspace.
enum class WorkspaceReaction : std::uint8_t {
  kHold,      ///< stop and hold where the robot is
  kViewPose,  ///< stop, then return to the view pose and leave following (the 5-DOF report)
};

/// Port (fulcrum) for projecting a target through the incision (servoing paper eq. 3).
struct PortConfig {
  bool enabled = false;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< b_R, robot base frame
  double instrument_length_mm = 0.0;                      ///< δ, wrist to tip
};

struct SafetyLimits {
  double cartesian_speed_max_mm_s = 100.0;  ///< tool point speed, hard limit
  double goal_step_max_mm = 20.0;           ///< largest accepted jump between successive goals
  double force_threshold_n = 0.0;           ///< disable above this force; 0: no force sensing
};

struct Watchdogs {
  std::int64_t host_hold_ns = 100'000'000;       ///< host silent → hold
  std::int64_t host_stop_ns = 500'000'000;       ///< host silent → stop and disable
  std::int64_t goal_stale_ns = 500'000'000;      ///< following without fresh goal → hold
  std::int64_t drive_heartbeat_ns = 50'000'000;  ///< drive silent → fault, stop
};

struct OverrunSupervisor {
  std::uint32_t max_consecutive = 3;  ///< this many overruns in a row → controlled stop
};

/// Which CAN adapter carries CANopen (docs/buses.md).
enum class CanTransportKind : std::uint8_t {
  kSlcan,      ///< Lawicel ASCII over a serial tty (CANable, USBtin)
  kSocketcan,  ///< a Linux SocketCAN interface (can0)
  kGsUsb,      ///< a candleLight / gs_usb adapter driven from userspace with libusb
};

/// How the drives are homed (CiA 402).
enum class HomingKind : std::uint8_t {
  kNone,   ///< absolute encoders: the drive's position is already the joint position
  kDrive,  ///< the drive's homing mode (6060h = 6) with `homing_method` (6098h)
};

/// `canopen:` section of a board file.
struct CanopenConfig {
  CanTransportKind transport = CanTransportKind::kSlcan;
  FixedName<96> device;  ///< tty path, interface name, or gs_usb "VID:PID[#serial]"
  std::uint32_t bitrate_bps = 1'000'000;            ///< CAN bit rate
  std::uint32_t tty_baud = 115200;                  ///< SLCAN serial line speed [bit/s]
  std::int64_t sdo_timeout_ns = 100'000'000;        ///< one SDO transfer at start-up
  std::int64_t boot_timeout_ns = 2'000'000'000;     ///< drives' boot-up / first heartbeat
  std::int64_t enable_timeout_ns = 1'000'000'000;   ///< CiA 402 power-up to operation enabled
  std::int64_t heartbeat_producer_ns = 10'000'000;  ///< written to each drive's 1017h
  HomingKind homing = HomingKind::kNone;
  std::int8_t homing_method = 35;  ///< 6098h (35: current position is home)
  std::int64_t homing_timeout_ns = 30'000'000'000;
  /// SYNC (and so the drives' setpoint and feedback rate) every sync_divider control cycles;
  /// raise it when the bus load of one SYNC per cycle is too high (docs/buses.md, bus load).
  std::uint8_t sync_divider = 1;
  /// TPDO2 (velocity and torque actual) every tpdo2_every SYNCs (transmission type N).
  std::uint8_t tpdo2_every = 1;
};

/// Modbus transport (docs/buses.md).
enum class ModbusTransport : std::uint8_t { kTcp, kRtu };
/// Order of the two 16-bit registers of a 32-bit value.
enum class WordOrder : std::uint8_t {
  kHighFirst,  ///< big-endian words: register n holds bits 31 … 16 (the common default)
  kLowFirst,   ///< register n holds bits 15 … 0
};

/// `modbus:` section of a board file. Each joint's node_id is its Modbus unit id.
struct ModbusConfig {
  ModbusTransport transport = ModbusTransport::kTcp;
  FixedName<96> device;         ///< "host:port" (TCP) or a tty path (RTU)
  std::uint32_t baud = 115200;  ///< RTU line speed
  char parity = 'N';            ///< RTU: 'N', 'E' or 'O'
  std::uint8_t stop_bits = 1;   ///< RTU
  WordOrder word_order = WordOrder::kHighFirst;
  std::int64_t timeout_ns = 10'000'000;     ///< one request's response time
  std::int64_t reconnect_ns = 500'000'000;  ///< wait between reconnection attempts
  std::uint32_t rate_divider = 1;           ///< I/O round at most every rate_divider control cycles
};

struct Board {
  // Ordered for packing (Eigen members first); see the loader for the file's sections.
  JointVector home = JointVector::Zero();  ///< [ju]; entries past n_joints are zero
  JointVector view = JointVector::Zero();

  BoardName name;
  std::int64_t period_ns = 1'000'000;
  std::size_t n_joints = 0;
  std::array<JointConfig, kMaxJoints> joints{};

  KinematicsConfig kinematics;  ///< n_joints and ranges mirror `joints`
  Workspace workspace;
  PortConfig port;

  PathLimits path;
  PathLaw path_law = PathLaw::kJerkLimited;  ///< `path.law`: which generator follows goals
  SafetyLimits safety;
  Watchdogs watchdogs;
  OverrunSupervisor overrun;
  CanopenConfig canopen;  ///< used when bus == kCanopen
  ModbusConfig modbus;    ///< used when bus == kModbus

  std::uint32_t id = 0;  ///< announced in WELCOME.board_id
  BusType bus = BusType::kSim;
  WorkspaceReaction workspace_reaction = WorkspaceReaction::kHold;
  bool has_sim = false;  ///< every joint has simulation parameters
};

}  // namespace sonoservo::fw
