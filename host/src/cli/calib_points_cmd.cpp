// `sonoservo calib pivot | register | port | ept`: the point-based calibrations.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calib/ept.hpp"
#include "calib/pivot.hpp"
#include "calib/port.hpp"
#include "calib/registration.hpp"
#include "cli/calib_cmd.hpp"
#include "cli/calib_io.hpp"
#include "cli/calib_output.hpp"

namespace sonoservo::host {
namespace {

std::string name_or(const std::string& name, const char* fallback) {
  return name.empty() ? std::string(fallback) : name;
}

bool read_points(const std::string& path, std::vector<Eigen::Vector3d>& out, std::string& error) {
  std::vector<calib_io::CsvRow> rows;
  if (!calib_io::read_csv(path, {3}, rows, error)) return false;
  out.clear();
  for (const calib_io::CsvRow& r : rows) out.emplace_back(r.values[0], r.values[1], r.values[2]);
  return true;
}

}  // namespace

int run_calib_pivot(const CalibOptions& opt) {
  const std::string cmd = "pivot";
  std::vector<calib_io::Pose> poses;
  std::string err;
  if (!calib_io::read_poses(opt.poses, poses, err)) return calib_fail(cmd, err);
  std::vector<Eigen::Isometry3d> t;
  t.reserve(poses.size());
  for (const calib_io::Pose& p : poses) t.push_back(p.pose);
  calib::PivotOptions po;
  if (opt.no_robust) po.irls_iterations = 0;
  const calib::PivotResult r = calib::calibrate_pivot(t, po);
  if (!r.ok) return calib_fail(cmd, r.error);
  CalibOutput out(cmd);
  Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();
  tip.translation() = r.tip_stylus_mm;
  out.transform(name_or(opt.from, "StylusTip"), name_or(opt.to, "Stylus"), tip, r.rms_mm);
  out.value("poses", static_cast<double>(t.size()));
  out.vector("tip_in_stylus_mm", r.tip_stylus_mm, "mm");
  out.vector("pivot_in_tracker_mm", r.pivot_tracker_mm, "mm");
  out.stats("residual", r.residuals_mm);
  out.value("rotation_spread_deg", r.rotation_spread_deg, "deg");
  out.value("tip_sd_mm", std::sqrt(r.tip_covariance_mm2.trace()), "mm");
  std::size_t down = 0;
  for (const double w : r.weights) down += w < 0.5 ? 1 : 0;
  out.value("downweighted_poses", static_cast<double>(down));
  return out.finish(opt);
}

int run_calib_register(const CalibOptions& opt) {
  const std::string cmd = "register";
  std::vector<Eigen::Vector3d> moving;
  std::vector<Eigen::Vector3d> fixed;
  std::string err;
  if (!read_points(opt.moving, moving, err) || !read_points(opt.fixed, fixed, err)) {
    return calib_fail(cmd, err);
  }
  if (moving.size() != fixed.size()) {
    return calib_fail(cmd, opt.moving + " has " + std::to_string(moving.size()) + " points and " +
                               opt.fixed + " " + std::to_string(fixed.size()) +
                               ": the files must list the same points in the same order");
  }
  calib::RegistrationOptions ro;
  ro.outlier_threshold_mm = opt.outlier_mm;
  const calib::RegistrationResult r = calib::register_points(moving, fixed, ro);
  if (!r.ok) return calib_fail(cmd, r.error);
  CalibOutput out(cmd);
  out.transform(name_or(opt.from, "Image"), name_or(opt.to, "Reference"), r.fixed_moving,
                r.fre_rms_mm);
  out.value("points", static_cast<double>(moving.size()));
  out.value("inliers", static_cast<double>(r.inliers));
  out.value("fre_mean_mm", r.fre_mean_mm, "mm");
  out.value("fre_rms_mm", r.fre_rms_mm, "mm");
  out.value("fre_max_mm", r.fre_max_mm, "mm");
  out.stats("loo_tre", r.loo_tre_mm);
  for (std::size_t i = 0; i < r.inlier.size(); ++i) {
    if (!r.inlier[i]) {
      out.text("outlier_" + std::to_string(i + 1), opt.moving + " row " + std::to_string(i + 1) +
                                                       ": residual " +
                                                       std::to_string(r.residuals_mm[i]) + " mm");
    }
  }
  if (opt.fle_mm > 0.0) {
    out.value("expected_fre_rms_mm", calib::expected_fre_rms(r.inliers, opt.fle_mm), "mm");
    if (opt.target.size() == 3) {
      std::vector<Eigen::Vector3d> used;
      for (std::size_t i = 0; i < moving.size(); ++i) {
        if (r.inlier[i]) used.push_back(moving[i]);
      }
      const Eigen::Vector3d target(opt.target[0], opt.target[1], opt.target[2]);
      out.value("predicted_tre_rms_mm", calib::predicted_tre_rms(used, opt.fle_mm, target), "mm");
    }
  }
  return out.finish(opt);
}

int run_calib_port(const CalibOptions& opt) {
  const std::string cmd = "port";
  std::vector<calib_io::CsvRow> rows;
  std::string err;
  if (!calib_io::read_csv(opt.lines, {6}, rows, err)) return calib_fail(cmd, err);
  std::vector<calib::Line3> lines;
  for (const calib_io::CsvRow& row : rows) {
    calib::Line3 l;
    l.point_mm = Eigen::Vector3d(row.values[0], row.values[1], row.values[2]);
    const Eigen::Vector3d d(row.values[3], row.values[4], row.values[5]);
    if (d.norm() < 1e-9) {
      return calib_fail(cmd,
                        opt.lines + ":" + std::to_string(row.line) + ": the direction is zero");
    }
    l.direction = d.normalized();
    lines.push_back(l);
  }
  const calib::PortResult r = calib::estimate_port(lines);
  if (!r.ok) return calib_fail(cmd, r.error);
  CalibOutput out(cmd);
  out.value("lines", static_cast<double>(lines.size()));
  out.vector("port_mm", r.port_mm, "mm");
  const Eigen::Vector3d sd = r.covariance_mm2.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.vector("port_sd_mm", sd, "mm");
  out.stats("line_distance", r.distances_mm);
  return out.finish(opt);
}

int run_calib_ept(const CalibOptions& opt) {
  const std::string cmd = "ept";
  std::vector<calib_io::CsvRow> rows;
  std::string err;
  if (!calib_io::read_csv(opt.profile, {2}, rows, err)) return calib_fail(cmd, err);
  calib::PeakFit fit = calib::PeakFit::kGaussian;
  if (opt.fit == "parabolic") {
    fit = calib::PeakFit::kParabolic;
  } else if (opt.fit != "gaussian") {
    std::fprintf(stderr, "error: --fit: expected gaussian or parabolic, got '%s'\n",
                 opt.fit.c_str());
    return 2;
  }
  std::vector<double> z;
  std::vector<double> v;
  for (const calib_io::CsvRow& r : rows) {
    z.push_back(r.values[0]);
    v.push_back(r.values[1]);
  }
  const calib::PeakResult r = calib::find_peak(z, v, fit);
  if (!r.ok) return calib_fail(cmd, opt.profile + ": " + r.error);
  CalibOutput out(cmd);
  out.value("samples", static_cast<double>(z.size()));
  out.text("fit", opt.fit);
  out.value("peak_position_mm", r.peak_position_mm, "mm");
  out.value("peak_value", r.peak_value);
  out.value("max_sample_position_mm", z[r.sample_index], "mm");
  out.value("fit_rms", r.fit_rms);
  return out.finish(opt);
}

}  // namespace sonoservo::host
