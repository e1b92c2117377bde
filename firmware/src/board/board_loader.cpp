#include "board/board_loader.hpp"

#include "board/board_bus.hpp"
#include "board/board_checks.hpp"
#include "board/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sonoservo::fw {
namespace {

constexpr double kPi = 3.141592653589793;

using namespace board_yaml;  // NOLINT(google-build-using-namespace): the loader's own layer

void check_name(const Value& v, std::size_t capacity, std::string_view text) {
  if (text.empty()) v.fail("must not be empty");
  if (text.size() > capacity) {
    v.fail("longer than " + std::to_string(capacity) + " characters (got " +
           std::to_string(text.size()) + ")");
  }
  for (const char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) v.fail("only letters, digits, '_', '-' and '.' (got '" + std::string(text) + "')");
  }
}

// ---------------------------------------------------------------------------------------------
// Sections.

struct KinematicsPart {
  std::size_t expected_joints = 0;  ///< 0: any (serial_dh: the number of links)
  YAML::Mark mark;
};

KinematicsPart read_kinematics(const Map& top, Board& b) {
  const Map m = top.map("kinematics");
  m.allow({"type", "l1_mm", "l2_mm", "base_offset_mm", "dh", "tool_mm"});
  KinematicsConfig& k = b.kinematics;
  const std::size_t type =
      m.get("type").choice({"cartesian3", "phantom_premium_1_5", "arm5", "serial_dh"});
  KinematicsPart part;
  part.mark = top.key_mark("kinematics");
  if (const auto t = m.opt("tool_mm")) k.tool_mm = t->vec3(5000.0);
  switch (type) {
    case 0:
      k.type = KinematicsType::kCartesian3;
      m.allow({"type", "tool_mm"}, "cartesian3 kinematics");
      part.expected_joints = 3;
      break;
    case 1: {
      k.type = KinematicsType::kPhantomPremium15;
      m.allow({"type", "l1_mm", "l2_mm", "base_offset_mm", "tool_mm"},
              "phantom_premium_1_5 kinematics");
      const Value l1 = m.get("l1_mm");
      k.l1_mm = l1.at_most(l1.positive(l1.number()), 2000.0, " mm");
      const Value l2 = m.get("l2_mm");
      k.l2_mm = l2.at_most(l2.positive(l2.number()), 2000.0, " mm");
      if (const auto o = m.opt("base_offset_mm")) k.base_offset_mm = o->vec3(5000.0);
      part.expected_joints = 3;
      break;
    }
    default: {
      const bool arm5 = type == 2;
      k.type = arm5 ? KinematicsType::kArm5 : KinematicsType::kSerialDh;
      m.allow({"type", "dh", "tool_mm"}, arm5 ? "arm5 kinematics" : "serial_dh kinematics");
      const Value dh = m.get("dh");
      const std::size_t n = arm5 ? dh.sequence(5, 5) : dh.sequence(1, kMaxJoints);
      for (std::size_t i = 0; i < n; ++i) {
        const Value item = dh.item(i);
        const Map link(item);
        link.allow({"a_mm", "alpha_rad", "d_mm", "theta_rad"});
        DhLink& l = k.dh[i];
        const std::string deg_hint = " rad (degrees instead of radians?)";
        const Value a = link.get("a_mm");
        l.a_mm = a.in_range(a.number(), -5000.0, 5000.0, " mm");
        const Value al = link.get("alpha_rad");
        l.alpha_rad = al.in_range(al.number(), -2.0 * kPi, 2.0 * kPi, deg_hint);
        const Value d = link.get("d_mm");
        l.d_mm = d.in_range(d.number(), -5000.0, 5000.0, " mm");
        const Value th = link.get("theta_rad");
        l.theta_rad = th.in_range(th.number(), -2.0 * kPi, 2.0 * kPi, deg_hint);
      }
      part.expected_joints = n;
      break;
    }
  }
  return part;
}

void read_joint(const Value& item, Board& b, std::size_t idx) {
  const Map m(item);
  m.allow({"name", "type", "range", "limits", "gear_ratio", "encoder_counts_per_rev", "node_id",
           "drive", "sim"});
  JointConfig& j = b.joints[idx];

  const Value name = m.get("name");
  const std::string text = name.text();
  check_name(name, decltype(j.name)::kCapacity, text);
  for (std::size_t i = 0; i < idx; ++i) {
    if (b.joints[i].name == text) name.fail("joints[" + std::to_string(i) + "] has this name too");
  }
  j.name.assign(text);

  const bool revolute = m.get("type").choice({"revolute", "prismatic"}) == 0;
  j.type = revolute ? JointType::kRevolute : JointType::kPrismatic;
  const std::string unit = revolute ? " rad" : " mm";

  {
    const Map r = m.map("range");
    r.allow({"min", "max"});
    const double bound = revolute ? 4.0 * kPi : 5000.0;
    const std::string hint = revolute ? " rad (degrees instead of radians?)" : " mm";
    const Value lo = r.get("min");
    j.range.min = lo.in_range(lo.number(), -bound, bound, hint);
    const Value hi = r.get("max");
    j.range.max = hi.in_range(hi.number(), -bound, bound, hint);
    if (!(j.range.max > j.range.min)) {
      hi.fail("must be > min (" + fmt(j.range.min) + ") (got " + raw(hi.node) + ")");
    }
    if (!revolute && j.range.max - j.range.min < 1.0) {
      hi.fail("range spans under 1 mm (metres instead of millimetres?)");
    }
  }
  {
    const Map l = m.map("limits");
    l.allow({"velocity", "acceleration", "effort", "following_error"});
    const Value v = l.get("velocity");
    j.velocity_max = v.at_most(v.positive(v.number()), revolute ? 50.0 : 5000.0, unit + "/s");
    const Value a = l.get("acceleration");
    j.acceleration_max = a.at_most(a.positive(a.number()), revolute ? 1e4 : 1e5, unit + "/s²");
    const Value e = l.get("effort");
    j.effort_max = e.at_most(e.positive(e.number()), 1e4, revolute ? " N·m" : " N");
    const Value f = l.get("following_error");
    j.following_error_max =
        f.at_most(f.positive(f.number()), j.range.max - j.range.min, " (the range's span)");
  }
  {
    const Value g = m.get("gear_ratio");
    j.gear_ratio = g.at_most(g.positive(g.number()), 1e4, "");
    j.encoder_counts_per_rev = static_cast<std::uint32_t>(
        m.get("encoder_counts_per_rev").integer(1, std::int64_t{1} << 30));
    const std::int64_t max_node = b.bus == BusType::kModbus ? 247 : 127;
    const Value node = m.get("node_id");
    j.bus_node_id = static_cast<std::uint8_t>(node.integer(1, max_node));
    for (std::size_t i = 0; i < idx; ++i) {
      if (b.joints[i].bus_node_id == j.bus_node_id) {
        node.fail("joints[" + std::to_string(i) + "] has node id " + raw(node.node) + " too");
      }
    }
  }
  {
    const Map d = m.map("drive");
    d.allow({"mode", "kp", "kd", "ff_inertia", "ff_viscous", "ff_coulomb"});
    constexpr DriveMode kModes[] = {DriveMode::kTorque, DriveMode::kPosition, DriveMode::kVelocity};
    j.drive_mode = kModes[d.get("mode").choice({"torque", "position", "velocity"})];
    const bool torque = j.drive_mode == DriveMode::kTorque;
    if (j.drive_mode == DriveMode::kVelocity) {
      // The controller sends q̇_ref + kp·(q_ref − q): kp is the position-loop gain [1/s].
      d.allow({"mode", "kp"}, "a velocity drive (kp [1/s] closes the position loop)");
      const Value kp = d.get("kp");
      j.gains.kp = kp.at_most(kp.positive(kp.number()), 1000.0, " 1/s");
    } else if (torque) {
      j.gains.kp = d.positive("kp");
      const Value kd = d.get("kd");
      j.gains.kd = kd.non_negative(kd.number());
      j.gains.ff_inertia = d.non_negative_or("ff_inertia", 0.0);
      j.gains.ff_viscous = d.non_negative_or("ff_viscous", 0.0);
      j.gains.ff_coulomb = d.non_negative_or("ff_coulomb", 0.0);
    } else {
      d.allow({"mode"}, "a position drive (the drive closes its own loop)");
    }
  }
  if (const auto sv = m.opt("sim")) {
    const Map s(*sv);
    s.allow({"inertia", "viscous", "coulomb", "stiction", "encoder_quantum", "effort_max",
             "position_loop_hz", "position_loop_damping", "end_stop_margin"});
    SimJointParams& p = j.sim;
    const Value in = s.get("inertia");
    p.inertia = in.at_most(in.positive(in.number()), 1e4, revolute ? " kg·m²" : " kg");
    p.viscous = s.non_negative_or("viscous", 0.0);
    p.coulomb = s.non_negative_or("coulomb", 0.0);
    p.stiction = p.coulomb;
    if (const auto st = s.opt("stiction")) {
      p.stiction = st->number();
      if (p.stiction < p.coulomb) {
        st->fail("must be >= coulomb (" + fmt(p.coulomb) + ") (got " + raw(st->node) + ")");
      }
    }
    p.encoder_quantum = s.non_negative_or("encoder_quantum", j.encoder_step());
    p.effort_max = j.effort_max;
    if (const auto em = s.opt("effort_max")) p.effort_max = em->positive(em->number());
    p.position_loop_hz = 30.0;
    if (const auto hz = s.opt("position_loop_hz")) {
      p.position_loop_hz = hz->in_range(hz->positive(hz->number()), 0.0, 500.0, " Hz");
    }
    p.position_loop_damping = 1.0;
    if (const auto z = s.opt("position_loop_damping")) {
      p.position_loop_damping = z->in_range(z->positive(z->number()), 0.0, 10.0);
    }
    p.end_stop_margin = s.non_negative_or("end_stop_margin", 0.05 * (j.range.max - j.range.min));
  }
}

std::size_t read_joints(const Map& top, Board& b, const KinematicsPart& kin) {
  const Value js = top.get("joints");
  if (!js.node.IsSequence())
    js.fail("expected a sequence of joints (got " + describe(js.node) + ")");
  const std::size_t n = js.node.size();
  if (n == 0) js.fail("at least one joint");
  if (n > kMaxJoints) {
    js.item(kMaxJoints).fail("at most " + std::to_string(kMaxJoints) + " joints");
  }
  for (std::size_t i = 0; i < n; ++i) read_joint(js.item(i), b, i);

  if (kin.expected_joints != n) {
    static constexpr std::array<const char*, 4> kNames = {"cartesian3", "phantom_premium_1_5",
                                                          "arm5", "serial_dh"};
    const auto t = static_cast<std::size_t>(b.kinematics.type);
    const std::string what =
        b.kinematics.type == KinematicsType::kSerialDh
            ? "kinematics.dh has " + std::to_string(kin.expected_joints) + " links"
            : "kinematics '" + std::string(kNames.at(t)) + "' has " +
                  std::to_string(kin.expected_joints) + " joints";
    top.ctx().fail(top.key_mark("joints"), "joints",
                   what + ", the file lists " + std::to_string(n));
  }
  // Joint types the kinematics fixes.
  for (std::size_t i = 0; i < n; ++i) {
    JointType want = b.joints[i].type;
    switch (b.kinematics.type) {
      case KinematicsType::kCartesian3:
        want = JointType::kPrismatic;
        break;
      case KinematicsType::kPhantomPremium15:
        want = JointType::kRevolute;
        break;
      case KinematicsType::kArm5:
        want = i == 2 ? JointType::kPrismatic : JointType::kRevolute;
        break;
      case KinematicsType::kSerialDh:
        break;
    }
    if (want != b.joints[i].type) {
      const Map jm(js.item(i));
      jm.get("type").fail(std::string("the kinematics needs a ") +
                          (want == JointType::kRevolute ? "revolute" : "prismatic") +
                          " joint here");
    }
    b.kinematics.dh[i].type = b.joints[i].type;
    b.kinematics.range[i] = b.joints[i].range;
  }
  b.kinematics.n_joints = n;

  // Simulation parameters: all joints or none; required on the simulated bus.
  std::size_t with_sim = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (Map(js.item(i)).has("sim")) ++with_sim;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Map jm(js.item(i));
    if (!jm.has("sim") && (with_sim > 0 || b.bus == BusType::kSim)) {
      top.ctx().fail(js.item(i).node.Mark(), index_path("joints", i) + ".sim",
                     b.bus == BusType::kSim ? "required field missing (bus is sim)"
                                            : "required field missing (other joints have one)");
    }
  }
  b.has_sim = with_sim == n;
  return n;
}

void read_workspace(const Map& top, Board& b) {
  const Map m = top.map("workspace");
  m.allow({"shape", "reaction", "min_mm", "max_mm", "centre_mm", "radius_mm", "z_min_mm",
           "z_max_mm", "planes"});
  Workspace& w = b.workspace;
  b.workspace_reaction = m.get("reaction").choice({"hold", "view_pose"}) == 0
                             ? WorkspaceReaction::kHold
                             : WorkspaceReaction::kViewPose;
  constexpr double kBound = 1e4;
  switch (m.get("shape").choice({"box", "cylinder", "polytope"})) {
    case 0: {
      w.shape = WorkspaceShape::kBox;
      m.allow({"shape", "reaction", "min_mm", "max_mm"}, "a box workspace");
      w.box_min_mm = m.get("min_mm").vec3(kBound);
      const Value hi = m.get("max_mm");
      w.box_max_mm = hi.vec3(kBound);
      for (Eigen::Index i = 0; i < 3; ++i) {
        if (!(w.box_max_mm(i) > w.box_min_mm(i))) {
          hi.item(static_cast<std::size_t>(i))
              .fail("must be > min_mm (" + fmt(w.box_min_mm(i)) + ") (got " +
                    raw(hi.node[static_cast<std::size_t>(i)]) + ")");
        }
      }
      break;
    }
    case 1: {
      w.shape = WorkspaceShape::kCylinder;
      m.allow({"shape", "reaction", "centre_mm", "radius_mm", "z_min_mm", "z_max_mm"},
              "a cylinder workspace");
      const Value c = m.get("centre_mm");
      static_cast<void>(c.sequence(2, 2));
      w.centre_mm = Eigen::Vector3d(c.item(0).in_range(c.item(0).number(), -kBound, kBound),
                                    c.item(1).in_range(c.item(1).number(), -kBound, kBound), 0.0);
      const Value r = m.get("radius_mm");
      w.radius_mm = r.at_most(r.positive(r.number()), kBound, " mm");
      const Value zlo = m.get("z_min_mm");
      w.z_min_mm = zlo.in_range(zlo.number(), -kBound, kBound);
      const Value zhi = m.get("z_max_mm");
      w.z_max_mm = zhi.in_range(zhi.number(), -kBound, kBound);
      if (!(w.z_max_mm > w.z_min_mm)) {
        zhi.fail("must be > z_min_mm (" + fmt(w.z_min_mm) + ") (got " + raw(zhi.node) + ")");
      }
      break;
    }
    default: {
      w.shape = WorkspaceShape::kPolytope;
      m.allow({"shape", "reaction", "planes"}, "a polytope workspace");
      const Value planes = m.get("planes");
      if (!planes.node.IsSequence()) {
        planes.fail("expected a sequence of planes (got " + describe(planes.node) + ")");
      }
      if (planes.node.size() < 4) {
        planes.fail("a bounded polytope needs at least 4 planes (got " +
                    std::to_string(planes.node.size()) + ")");
      }
      const std::size_t n = planes.sequence(4, Workspace::kMaxPlanes);
      for (std::size_t i = 0; i < n; ++i) {
        const Value item = planes.item(i);
        const Map pm(item);
        pm.allow({"normal", "offset_mm"});
        const Value nv = pm.get("normal");
        w.normal[i] = nv.vec3(1e6);
        if (!(w.normal[i].norm() > 1e-9)) nv.fail("normal must not be zero");
        const Value d = pm.get("offset_mm");
        w.offset_mm[i] = d.in_range(d.number(), -1e9, 1e9);
      }
      w.n_planes = n;
      break;
    }
  }
}

void read_port(const Map& top, Board& b) {
  if (!top.has("port")) return;
  const Map m = top.map("port");
  m.allow({"position_mm", "instrument_length_mm"});
  b.port.enabled = true;
  b.port.position_mm = m.get("position_mm").vec3(1e4);
  const Value l = m.get("instrument_length_mm");
  b.port.instrument_length_mm = l.at_most(l.positive(l.number()), 2000.0, " mm");
}

void read_pose(const Map& poses, std::string_view key, Board& b, JointVector& q) {
  const Value v = poses.get(key);
  if (!v.node.IsSequence() || v.node.size() != b.n_joints) {
    v.fail("expected " + std::to_string(b.n_joints) + " joint values, one per joint (got " +
           describe(v.node) +
           (v.node.IsSequence() ? " of " + std::to_string(v.node.size()) : std::string()) + ")");
  }
  q.setZero();
  for (std::size_t i = 0; i < b.n_joints; ++i) {
    const Value e = v.item(i);
    const double x = e.number();
    const JointRange& r = b.joints[i].range;
    if (x < r.min || x > r.max) {
      e.fail("outside joints[" + std::to_string(i) + "] (" + std::string(b.joints[i].name.view()) +
             ") range [" + fmt(r.min) + ", " + fmt(r.max) + "] (got " + raw(e.node) + ")");
    }
    q(static_cast<Eigen::Index>(i)) = x;
  }
}

std::int64_t ms_to_ns(const Value& v, double lo_ms, double hi_ms) {
  const double ms = v.in_range(v.number(), lo_ms, hi_ms, " ms");
  return std::llround(ms * 1e6);
}

void read_timing(const Map& top, Board& b) {
  if (const auto p = top.opt("period_us")) {
    b.period_ns = p->integer(100, 100'000) * 1000;
  }
  const double period_ms = static_cast<double>(b.period_ns) * 1e-6;
  if (top.has("watchdogs")) {
    const Map m = top.map("watchdogs");
    m.allow({"host_hold_ms", "host_stop_ms", "goal_stale_ms", "drive_heartbeat_ms"});
    Watchdogs& w = b.watchdogs;
    if (const auto v = m.opt("host_hold_ms")) w.host_hold_ns = ms_to_ns(*v, period_ms, 60'000.0);
    if (const auto v = m.opt("host_stop_ms")) w.host_stop_ns = ms_to_ns(*v, period_ms, 60'000.0);
    if (const auto v = m.opt("goal_stale_ms")) w.goal_stale_ns = ms_to_ns(*v, period_ms, 60'000.0);
    if (const auto v = m.opt("drive_heartbeat_ms")) {
      w.drive_heartbeat_ns = ms_to_ns(*v, 2.0 * period_ms, 10'000.0);
    }
    if (!(w.host_stop_ns > w.host_hold_ns)) {
      const YAML::Mark at = m.has("host_stop_ms") ? m.get("host_stop_ms").node.Mark()
                                                  : m.get("host_hold_ms").node.Mark();
      top.ctx().fail(
          at, m.has("host_stop_ms") ? "watchdogs.host_stop_ms" : "watchdogs.host_hold_ms",
          "host_stop_ms (" + fmt(static_cast<double>(w.host_stop_ns) * 1e-6) +
              ") must be > host_hold_ms (" + fmt(static_cast<double>(w.host_hold_ns) * 1e-6) + ")");
    }
  }
  if (top.has("overrun")) {
    const Map m = top.map("overrun");
    m.allow({"max_consecutive"});
    if (const auto v = m.opt("max_consecutive")) {
      b.overrun.max_consecutive = static_cast<std::uint32_t>(v->integer(1, 1000));
    }
  }
}

void read_limits(const Map& top, Board& b) {
  {
    const Map m = top.map("safety");
    m.allow({"cartesian_speed_max_mm_s", "goal_step_max_mm", "force_threshold_n"});
    const Value v = m.get("cartesian_speed_max_mm_s");
    b.safety.cartesian_speed_max_mm_s = v.at_most(v.positive(v.number()), 5000.0, " mm/s");
    const Value g = m.get("goal_step_max_mm");
    b.safety.goal_step_max_mm = g.at_most(g.positive(g.number()), 1e4, " mm");
    if (const auto f = m.opt("force_threshold_n")) {
      b.safety.force_threshold_n = f->at_most(f->positive(f->number()), 1e4, " N");
    }
  }
  {
    const Map m = top.map("path");
    m.allow({"law", "v_max_mm_s", "a_max_mm_s2", "j_max_mm_s3"});
    if (const auto law = m.opt("law")) {
      b.path_law = law->choice({"jerk_limited", "constant_velocity"}) == 0
                       ? PathLaw::kJerkLimited
                       : PathLaw::kConstantVelocity;
    }
    const Value v = m.get("v_max_mm_s");
    b.path.v_max_mm_s = v.positive(v.number());
    if (b.path.v_max_mm_s > b.safety.cartesian_speed_max_mm_s) {
      v.fail("must be <= safety.cartesian_speed_max_mm_s (" +
             fmt(b.safety.cartesian_speed_max_mm_s) + ") (got " + raw(v.node) + ")");
    }
    if (b.path_law == PathLaw::kJerkLimited) {
      b.path.a_max_mm_s2 = m.positive("a_max_mm_s2");
      b.path.j_max_mm_s3 = m.positive("j_max_mm_s3");
    } else {
      // Eq. 9 moves at v without acceleration or jerk limits: these are optional (unused).
      if (const auto a = m.opt("a_max_mm_s2")) b.path.a_max_mm_s2 = a->positive(a->number());
      if (const auto j = m.opt("j_max_mm_s3")) b.path.j_max_mm_s3 = j->positive(j->number());
    }
  }
}

Board parse(const YAML::Node& root, const Ctx& ctx) {
  const Map top(ctx, root, "", YAML::Mark());
  top.allow({"name", "id", "bus", "period_us", "kinematics", "joints", "workspace", "port", "poses",
             "path", "safety", "watchdogs", "overrun", "canopen", "modbus"});
  Board b;
  const Value name = top.get("name");
  const std::string text = name.text();
  check_name(name, BoardName::kCapacity, text);
  b.name.assign(text);
  b.id = static_cast<std::uint32_t>(top.get("id").integer(0, std::int64_t{0xFFFF'FFFF}));
  switch (top.get("bus").choice({"sim", "canopen", "modbus"})) {
    case 0:
      b.bus = BusType::kSim;
      break;
    case 1:
      b.bus = BusType::kCanopen;
      break;
    default:
      b.bus = BusType::kModbus;
      break;
  }
  read_timing(top, b);
  const KinematicsPart kin = read_kinematics(top, b);
  b.n_joints = read_joints(top, b, kin);
  read_workspace(top, b);
  read_port(top, b);
  {
    const Map poses = top.map("poses");
    poses.allow({"home", "view"});
    read_pose(poses, "home", b, b.home);
    read_pose(poses, "view", b, b.view);
    // The poses the robot is sent to without a goal check: their tool points must lie in the
    // workspace (the supervisor would fault on the first setpoint outside it).
    for (const auto& [key, q] :
         {std::pair<std::string_view, const JointVector*>{"home", &b.home}, {"view", &b.view}}) {
      const std::string problem = check_pose(b, *q);
      if (!problem.empty()) ctx.fail(poses.key_mark(key), "poses." + std::string(key), problem);
    }
  }
  read_limits(top, b);
  read_bus_sections(top, b);
  return b;
}

bool load(const std::string& file_name, const std::string* text, Board& out, std::string& error) {
  const Ctx ctx(file_name);
  try {
    const YAML::Node root = text != nullptr ? YAML::Load(*text) : YAML::LoadFile(file_name);
    if (!root.IsDefined() || root.IsNull()) {
      error = file_name + ":1:1: (top level): the file is empty";
      return false;
    }
    out = parse(root, ctx);
    return true;
  } catch (const LoadError& e) {
    error = e.message;
  } catch (const YAML::BadFile&) {
    error = file_name + ": cannot open the file";
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    const int column = e.mark.is_null() ? 1 : e.mark.column + 1;
    error = file_name + ":" + std::to_string(line) + ":" + std::to_string(column) +
            ": malformed YAML: " + e.msg;
  } catch (const std::exception& e) {
    error = file_name + ": " + e.what();
  }
  return false;
}

}  // namespace

bool load_board(const std::string& path, Board& out, std::string& error) {
  return load(path, nullptr, out, error);
}

bool load_board_from_string(const std::string& yaml, const std::string& file_name, Board& out,
                            std::string& error) {
  return load(file_name, &yaml, out, error);
}

}  // namespace sonoservo::fw
