// `sonoservo calib hand-eye | marker | mock-probe`: the rotation-based calibrations.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calib/hand_eye.hpp"
#include "calib/mock_probe.hpp"
#include "calib/robot_world.hpp"
#include "cli/calib_cmd.hpp"
#include "cli/calib_io.hpp"
#include "cli/calib_output.hpp"

namespace sonoservo::host {
namespace {

std::string name_or(const std::string& name, const char* fallback) {
  return name.empty() ? std::string(fallback) : name;
}

bool read_pairs(const CalibOptions& opt, std::vector<Eigen::Isometry3d>& a,
                std::vector<Eigen::Isometry3d>& b, std::string& err) {
  std::vector<calib_io::Pose> pa;
  std::vector<calib_io::Pose> pb;
  if (!calib_io::read_poses(opt.robot, pa, err) || !calib_io::read_poses(opt.tracker, pb, err)) {
    return false;
  }
  return calib_io::pair_by_time(pa, opt.robot, pb, opt.tracker, opt.max_dt_s, a, b, err);
}

}  // namespace

int run_calib_hand_eye(const CalibOptions& opt) {
  const std::string cmd = "hand-eye";
  calib::HandEyeMethod method = calib::HandEyeMethod::kRefined;
  if (opt.method == "tsai") {
    method = calib::HandEyeMethod::kTsaiLenz;
  } else if (opt.method == "park") {
    method = calib::HandEyeMethod::kParkMartin;
  } else if (opt.method == "daniilidis") {
    method = calib::HandEyeMethod::kDaniilidis;
  } else if (opt.method != "refined") {
    std::fprintf(stderr, "error: --method: expected tsai, park, daniilidis or refined, got '%s'\n",
                 opt.method.c_str());
    return 2;
  }
  std::vector<Eigen::Isometry3d> robot;
  std::vector<Eigen::Isometry3d> tracker;
  std::string err;
  if (!read_pairs(opt, robot, tracker, err)) return calib_fail(cmd, err);
  const calib::HandEyeResult r = calib::hand_eye(robot, tracker, method);
  if (!r.ok) return calib_fail(cmd, r.error);
  CalibOutput out(cmd);
  out.transform(name_or(opt.from, "Camera"), name_or(opt.to, "Gripper"), r.x,
                r.translation_residual_mm);
  out.text("method", opt.method);
  out.value("poses", static_cast<double>(robot.size()));
  out.value("motions", static_cast<double>(r.motions));
  out.value("axis_spread_deg", r.axis_spread_deg, "deg");
  out.value("rotation_residual_rms_deg", r.rotation_residual_deg, "deg");
  out.value("translation_residual_rms_mm", r.translation_residual_mm, "mm");
  // Repeatability as report 001 §3.6.3 gives it: the fixed target predicted from every pose.
  const calib::HandEyeSpread spread = calib::hand_eye_spread(r.x, robot, tracker);
  if (spread.ok) {
    out.value("target_spread_mean_mm", spread.position_mean_mm, "mm");
    out.value("target_spread_rms_mm", spread.position_rms_mm, "mm");
    out.value("target_spread_max_mm", spread.position_max_mm, "mm");
    out.vector("target_spread_sd_mm", spread.position_std_mm, "mm");
    out.value("target_rotation_spread_rms_deg", spread.rotation_rms_deg, "deg");
  }
  return out.finish(opt);
}

int run_calib_marker(const CalibOptions& opt) {
  const std::string cmd = "marker";
  std::vector<Eigen::Isometry3d> wrist;
  std::vector<Eigen::Isometry3d> marker;
  std::string err;
  if (!read_pairs(opt, wrist, marker, err)) return calib_fail(cmd, err);
  const calib::RobotWorldResult r = calib::marker_to_wrist(wrist, marker);
  if (!r.ok) return calib_fail(cmd, r.error);
  CalibOutput out(cmd);
  out.transform("Marker", "Wrist", r.x, r.translation_residual_mm);
  out.transform("Image", "Robot", r.y, r.translation_residual_mm);
  out.value("poses", static_cast<double>(wrist.size()));
  out.value("rotation_residual_rms_deg", r.rotation_residual_deg, "deg");
  out.value("translation_residual_rms_mm", r.translation_residual_mm, "mm");
  return out.finish(opt);
}

int run_calib_mock_probe(const CalibOptions& opt) {
  const std::string cmd = "mock-probe";
  std::vector<calib_io::CsvRow> rows;
  std::string err;
  if (!calib_io::read_csv(opt.points, {3}, rows, err)) return calib_fail(cmd, err);
  if (rows.size() != 3) {
    return calib_fail(cmd, opt.points +
                               ": expected 3 points (origin, on +x, in the xy plane), got " +
                               std::to_string(rows.size()));
  }
  const auto p = [&](std::size_t i) {
    return Eigen::Vector3d(rows[i].values[0], rows[i].values[1], rows[i].values[2]);
  };
  const calib::ThreePointFrame r = calib::three_point_frame(p(0), p(1), p(2));
  if (!r.ok) return calib_fail(cmd, opt.points + ": " + r.error);
  CalibOutput out(cmd);
  out.transform(name_or(opt.from, "MockProbe"), name_or(opt.to, "Reference"), r.frame_ref,
                std::nan(""));
  out.value("orthogonality_error_deg", r.orthogonality_error_deg, "deg");
  out.value("x_length_mm", r.x_length_mm, "mm");
  out.value("y_length_mm", r.y_length_mm, "mm");
  return out.finish(opt);
}

}  // namespace sonoservo::host
