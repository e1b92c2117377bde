#include "world/lockstep.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <span>

#include "bus/sim_bus.hpp"
#include "calib/port.hpp"
#include "control/joint_controller.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"
#include "kinematics/factory.hpp"
#include "sim_us/scene.hpp"
#include "sim_us/us_generator.hpp"
#include "volume/volume.hpp"
#include "world/sim_scanner.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {

namespace {

constexpr std::int64_t kPeriodNs = 1'000'000;  // the controller's 1 kHz cycle
constexpr std::int64_t kHistoryNs = 2'000'000'000;

// The robot's own view at one cycle: what the host would read from STATE (tip) and what the
// port estimate needs (the wrist, from the measured joints).
struct RobotSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist_mm = Eigen::Vector3d::Zero();
};

struct Pending {
  std::int64_t due_ns = 0;
  bool is_goal = true;
  protocol::Goal goal;
  protocol::Command command;
};

}  // namespace

// One instance per world, members grouped by role rather than packed by size.
struct LockstepWorld::Impl {  // NOLINT(clang-analyzer-optin.performance.Padding)
  WorldOptions opt;
  fw::Board truth;  // the real robot and port
  fw::Board model;  // what the controller is told (port with its error)
  fw::KinematicsStorage kin_storage;
  const fw::Kinematics* kin = nullptr;
  std::unique_ptr<fw::SimBus> bus;
  std::unique_ptr<fw::JointController> ctl;

  Eigen::Isometry3d T_r_i_true = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_r_i_est = Eigen::Isometry3d::Identity();
  sim_us::ImagingParams imaging;
  sim_us::Scene scene;
  sim_us::Workspace ws;
  volume::Volume vol;
  std::unique_ptr<detect::Detector> detector;
  std::unique_ptr<detect::PoseFilter> filter;
  std::unique_ptr<InstrumentServo> servo;
  host::calib::PortEstimator port_est;
  Eigen::Vector3d port_estimate = Eigen::Vector3d::Zero();
  bool have_port_estimate = false;

  std::int64_t now_ns = 1'000'000'000;
  std::int64_t next_volume_ns = 0;
  std::int64_t volume_period_ns = 40'000'000;
  std::int64_t next_port_update_ns = 0;
  std::int64_t history_stale_until_ns = 0;  // tips before this were on another port model
  std::uint64_t volume_index = 0;
  std::uint32_t goal_id = 0;
  std::uint32_t request_id = 0;
  double theta = 0.0;
  bool visible = true;
  tracking::ImageBox full_box;
  bool have_marker = false;
  Eigen::Vector3d marker_centre = Eigen::Vector3d::Zero();  // image [mm]
  std::deque<RobotSample> history;
  std::vector<Pending> pending;
  std::vector<Sample> samples;
  WorldCounters counters;

  [[nodiscard]] fw::JointVector true_q() {
    fw::JointVector q = fw::JointVector::Zero();
    for (std::size_t i = 0; i < truth.n_joints; ++i) {
      q[static_cast<Eigen::Index>(i)] = bus->plant().read(i).position;
    }
    return q;
  }
  [[nodiscard]] InstrumentState true_instrument() {
    return instrument_from_wrist(kin->forward(true_q()).position_mm, truth.port.position_mm,
                                 truth.port.instrument_length_mm);
  }

  void command(protocol::CommandCode code, std::span<const float> args = {}) {
    protocol::Command c;
    c.request_id = ++request_id;
    c.code = code;
    c.arg_count = static_cast<std::uint8_t>(std::min(args.size(), c.args.size()));
    std::copy_n(args.begin(), c.arg_count, c.args.begin());
    if (!ctl->on_command(c, now_ns).ok()) ++counters.goals_refused;
  }

  void cycle() {
    now_ns += kPeriodNs;
    // Deliver what is due, in order.
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->due_ns > now_ns) {
        ++it;
        continue;
      }
      const fw::Outcome out =
          it->is_goal ? ctl->on_goal(it->goal, now_ns) : ctl->on_command(it->command, now_ns);
      if (!out.ok()) {
        ++counters.goals_refused;
        counters.last_refusal = static_cast<std::uint8_t>(out.reason);
      } else if (!it->is_goal && it->command.code == protocol::CommandCode::kSetPort) {
        current_port = {it->command.args[0], it->command.args[1], it->command.args[2]};
        history_stale_until_ns = now_ns;
        ++counters.port_updates;
      }
      it = pending.erase(it);
    }
    bus->begin_cycle(now_ns);
    ctl->step(now_ns, 1e-3, now_ns, false);
    bus->end_cycle(now_ns);
    bus->advance(kPeriodNs);
    ++counters.cycles;
    history.push_back({now_ns, ctl->tip_mm(), kin->forward(ctl->q_measured()).position_mm});
    while (!history.empty() && history.front().t_ns < now_ns - kHistoryNs) history.pop_front();
    if (now_ns >= next_volume_ns) {
      next_volume_ns += volume_period_ns;
      if (volume_index++ % static_cast<std::uint64_t>(std::max(1, opt.analyse_every)) == 0) {
        analyse();
      }
    }
  }

  // The robot's tip and wrist at time t (the newest cycle not after it).
  [[nodiscard]] const RobotSample& robot_at(std::int64_t t_ns) const {
    auto it = std::upper_bound(history.begin(), history.end(), t_ns,
                               [](std::int64_t t, const RobotSample& s) { return t < s.t_ns; });
    if (it != history.begin()) --it;
    return *it;
  }

  // Moves a detection made in a sub-volume at `offset` [mm] into the full image's frame: frame A
  // is re-derived at the full box's entry point and t and the ridge positions follow it, so the
  // filter sees one consistent frame whatever the ROI.
  void rebase(detect::Detection& d, const Eigen::Vector3d& offset) const {
    d.axis.point_mm += offset;
    d.pose.T_i_m.translation() += offset;
    d.pose.tip_mm += offset;
    if (!d.shaft_ok()) return;
    tracking::FrameOptions fo;
    fo.tip_direction_hint = d.frame.z_axis();
    const tracking::InstrumentFrame full =
        tracking::frame_a_from_line(d.axis.point_mm, d.frame.z_axis(), full_box, fo);
    if (!full.ok()) {
      d.status = detect::DetectStatus::kFrameFailed;
      return;
    }
    const double shift = (d.frame.origin_mm() + offset - full.origin_mm()).dot(full.z_axis());
    d.marker.t_mm += shift;
    d.window_t_mm += shift;
    for (double& l : d.ridge_l_mm) l += shift;
    d.frame = full;
    if (d.ok()) {
      d.pose = tracking::compose_instrument_pose(full, d.marker, detector->options().geometry);
    }
  }

  void analyse() {
    ++counters.volumes;
    const InstrumentState inst = true_instrument();
    const Eigen::Isometry3d T_i_r = T_r_i_true.inverse();
    const Eigen::Vector3d tip_i = T_i_r * inst.tip_mm;
    const Eigen::Vector3d axis_i = T_i_r.linear() * inst.axis;
    detect::FilteredPose fp;
    const double t_s = static_cast<double>(now_ns) * 1e-9;
    if (visible) {
      const Eigen::Isometry3d T_i_m =
          sim_us::pose_from_tip(tip_i, axis_i, theta, full_box, scene.instrument).T_i_m;
      // The ROI around the last tracked marker centre (the whole image until locked).
      const Roi roi = roi_around(marker_centre, imaging, have_marker ? opt.roi_voxels : 0);
      const sim_us::ImagingParams& params = roi.params;
      const Eigen::Vector3d& offset = roi.offset_mm;
      scene.T_i_m = T_i_m;
      scene.T_i_m.translation() -= offset;
      const sim_us::GenerateResult g =
          sim_us::generate(scene, params, opt.seed * 1'000'003ULL + volume_index, vol, ws);
      detect::Detection d;
      if (g.ok()) {
        d = detector->detect(vol);
        rebase(d, offset);
      }
      fp = filter->update(d, t_s);
      have_marker = fp.valid;
      if (fp.valid) marker_centre = fp.pose.T_i_m * Eigen::Vector3d(0.0, 0.0, 12.5);
    } else {
      detect::Detection none;
      none.status = detect::DetectStatus::kNoInstrument;
      fp = filter->update(none, t_s);
    }
    ServoInput in;
    in.tracked = fp.valid;
    in.tip_image_mm = fp.pose.tip_mm;
    const RobotSample& rs = robot_at(now_ns);
    in.robot_tip_mm = rs.tip_mm;
    const ServoOutput out = servo->update(in);
    counters.tracked += fp.valid ? 1U : 0U;

    protocol::Goal g;
    g.goal_id = ++goal_id;
    g.sample_time_ns = now_ns;
    g.target_valid = out.valid;
    for (int k = 0; k < 3; ++k) {
      g.position_mm[static_cast<std::size_t>(k)] =
          static_cast<float>(out.valid ? out.goal_robot_mm[k] : rs.tip_mm[k]);
    }
    g.speed_limit_mm_s = static_cast<float>(servo->options().speed_mm_s);
    const auto delay_ns =
        static_cast<std::int64_t>(std::ceil((opt.analysis_latency_s + opt.link_delay_s) * 1e9));
    pending.push_back({now_ns + delay_ns, true, g, {}});
    ++counters.goals;

    if (opt.online_port && fp.valid && now_ns >= history_stale_until_ns) update_port(fp, rs);

    Sample s;
    s.t_s = t_s - 1.0;
    s.true_tip_image = tip_i;
    s.tracked_tip_image = fp.pose.tip_mm;
    s.tracked = fp.valid;
    s.target_image = servo->target();
    s.goal_robot = out.goal_robot_mm;
    s.goal_valid = out.valid;
    s.true_error_mm = (tip_i - servo->target()).norm();
    s.model_tip_error_mm = (ctl->tip_mm() - inst.tip_mm).norm();
    s.port_error_mm = (controller_port() - truth.port.position_mm).norm();
    s.mode = static_cast<std::uint8_t>(ctl->mode());
    samples.push_back(s);
  }

  // Shaft line in the robot frame: from the measured wrist through the tracked tip mapped with
  // the registration (the wrist is known to the encoders' accuracy; the tip's registration
  // error tilts the line by only ‖error‖/δ).
  void update_port(const detect::FilteredPose& fp, const RobotSample& rs) {
    const Eigen::Vector3d tip_r = T_r_i_est * fp.pose.tip_mm;
    host::calib::Line3 line{rs.wrist_mm, tip_r - rs.wrist_mm};
    port_est.forget(opt.port_forgetting);
    port_est.add(line);
    if (static_cast<int>(port_est.count()) < opt.port_min_lines) return;
    const host::calib::PortResult r = port_est.estimate();
    if (!r.ok) return;
    port_estimate = r.port_mm;
    have_port_estimate = true;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(r.covariance_mm2);
    const double sigma = std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
    if (now_ns < next_port_update_ns || !(sigma < opt.port_max_sigma_mm)) return;
    next_port_update_ns = now_ns + static_cast<std::int64_t>(opt.port_update_period_s * 1e9);
    Pending p;
    p.due_ns = now_ns + static_cast<std::int64_t>(opt.link_delay_s * 1e9);
    p.is_goal = false;
    p.command.request_id = ++request_id;
    p.command.code = protocol::CommandCode::kSetPort;
    p.command.arg_count = 3;
    for (int k = 0; k < 3; ++k) {
      p.command.args[static_cast<std::size_t>(k)] = static_cast<float>(r.port_mm[k]);
    }
    pending.push_back(p);
  }

  [[nodiscard]] Eigen::Vector3d controller_port() const {
    // The controller's port: the model board's until a SET_PORT was applied.
    return current_port;
  }
  Eigen::Vector3d current_port = Eigen::Vector3d::Zero();
};

LockstepWorld::LockstepWorld() : impl_(std::make_unique<Impl>()) {}
LockstepWorld::~LockstepWorld() = default;

bool LockstepWorld::init(const fw::Board& board, const WorldOptions& opt, std::string& error) {
  Impl& w = *impl_;
  w.opt = opt;
  if (!board.has_sim) {
    error = "the board has no simulation parameters (sim: per joint)";
    return false;
  }
  if (!board.port.enabled) {
    error = "the board has no port: instrument servoing needs a port robot";
    return false;
  }
  if (!(opt.volume_rate_hz > 0.0) || opt.volume_rate_hz > 1000.0) {
    error = "volume rate must be in (0, 1000] Hz";
    return false;
  }
  w.truth = board;
  w.model = board;
  w.model.port.position_mm += opt.port_error_mm;
  w.current_port = w.model.port.position_mm;
  w.kin = fw::make_kinematics(board.kinematics, w.kin_storage);
  if (w.kin == nullptr) {
    error = "the board's kinematics could not be built";
    return false;
  }
  w.bus = std::make_unique<fw::SimBus>(w.truth, board.home);
  if (!w.bus->init(error)) return false;
  w.ctl = std::make_unique<fw::JointController>(w.model, *w.kin, *w.bus);

  w.imaging.depth_axis = opt.depth_axis;
  w.imaging.subrays = opt.subrays;
  w.imaging.scale_noise(opt.noise);
  if (std::string_view p = w.imaging.problem(); !p.empty()) {
    error = "imaging: " + std::string(p);
    return false;
  }
  w.full_box = w.imaging.box();
  detect::DetectorOptions dopt;
  dopt.depth_axis = opt.depth_axis;
  dopt.seed = opt.seed;
  w.detector = std::make_unique<detect::Detector>(dopt);
  w.filter = std::make_unique<detect::PoseFilter>(detect::PoseFilterOptions{}, dopt.geometry);
  w.volume_period_ns = static_cast<std::int64_t>(std::llround(1e9 / opt.volume_rate_hz));
  w.theta = opt.theta_rad;
  w.samples.reserve(static_cast<std::size_t>(std::max(
      1.0, opt.expected_duration_s * opt.volume_rate_hz / std::max(1, opt.analyse_every))));

  // The image placement from the true instrument at home.
  const InstrumentState home = w.true_instrument();
  if (!home.ok) {
    error = "the instrument at home passes through the wrist (port at the wrist)";
    return false;
  }
  const Eigen::Vector3d home_i = image_point_from_paper(opt.home_image_paper_mm, opt.depth_axis);
  w.T_r_i_true =
      place_image(home, home_i, opt.pitch_deg * std::numbers::pi / 180.0, opt.depth_axis);
  w.T_r_i_est =
      perturb(w.T_r_i_true, opt.registration_rotation_deg, opt.registration_translation_mm);
  w.servo = std::make_unique<InstrumentServo>(opt.servo, w.T_r_i_est);
  w.servo->set_target(home_i);

  // Power up, home, follow: as an operator would, with bounded waits.
  auto wait_for = [&](protocol::Mode m, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 1000.0) && w.ctl->mode() != m; ++i) w.cycle();
    return w.ctl->mode() == m;
  };
  w.next_volume_ns = std::numeric_limits<std::int64_t>::max();  // no imaging during set-up
  w.command(protocol::CommandCode::kStartup);
  if (!wait_for(protocol::Mode::kIdle, 2.0)) {
    error = "the simulated robot did not power up";
    return false;
  }
  w.command(protocol::CommandCode::kHome);
  for (int i = 0; i < 20; ++i) w.cycle();
  if (!wait_for(protocol::Mode::kIdle, 10.0)) {
    error = "the simulated robot did not reach home";
    return false;
  }
  w.command(protocol::CommandCode::kFollow);
  if (w.ctl->mode() != protocol::Mode::kFollowing) {
    error = "the controller refused FOLLOW";
    return false;
  }
  w.counters = {};
  w.next_volume_ns = w.now_ns + w.volume_period_ns;
  return true;
}

void LockstepWorld::set_target(const Eigen::Vector3d& image_mm) {
  impl_->servo->set_target(image_mm);
}
void LockstepWorld::set_theta(double theta_rad) {
  impl_->theta = theta_rad;
}
void LockstepWorld::set_instrument_visible(bool visible) {
  impl_->visible = visible;
}
void LockstepWorld::set_speed(double speed_mm_s) {
  impl_->servo->set_speed(speed_mm_s);
}

void LockstepWorld::run_for(double seconds) {
  const auto n = static_cast<std::int64_t>(std::llround(seconds * 1000.0));
  for (std::int64_t i = 0; i < n; ++i) impl_->cycle();
}

double LockstepWorld::time_s() const {
  return static_cast<double>(impl_->now_ns) * 1e-9 - 1.0;
}
const std::vector<Sample>& LockstepWorld::samples() const {
  return impl_->samples;
}
const WorldCounters& LockstepWorld::counters() const {
  return impl_->counters;
}
Eigen::Vector3d LockstepWorld::true_tip_image() const {
  return impl_->T_r_i_true.inverse() * impl_->true_instrument().tip_mm;
}
Eigen::Vector3d LockstepWorld::controller_port() const {
  return impl_->controller_port();
}
Eigen::Vector3d LockstepWorld::true_port() const {
  return impl_->truth.port.position_mm;
}
bool LockstepWorld::port_estimate(Eigen::Vector3d& port_mm) const {
  port_mm = impl_->port_estimate;
  return impl_->have_port_estimate;
}
std::uint8_t LockstepWorld::mode() const {
  return static_cast<std::uint8_t>(impl_->ctl->mode());
}
std::uint32_t LockstepWorld::faults() const {
  return impl_->ctl->faults();
}
const Eigen::Isometry3d& LockstepWorld::T_r_i_true() const {
  return impl_->T_r_i_true;
}

}  // namespace sonoservo::world
