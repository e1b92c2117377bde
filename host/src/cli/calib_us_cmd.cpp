// `sonoservo calib us-pointer | chain-error`: ultrasound calibration and the chain error budget.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "calib/error_budget.hpp"
#include "calib/us_pointer.hpp"
#include "cli/calib_cmd.hpp"
#include "cli/calib_io.hpp"
#include "cli/calib_output.hpp"

namespace sonoservo::host {
namespace {

std::string name_or(const std::string& name, const char* fallback) {
  return name.empty() ? std::string(fallback) : name;
}

// The 12 numbers from `first` on: the top 3x4 of a pose, row by row.
Eigen::Isometry3d pose_from_row(const std::vector<double>& v, std::size_t first) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 4; ++j) {
      t(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[first + 4 * i + j];
    }
  }
  return t;
}

std::string at(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// A number at key `key` of `n`, or `fallback` when absent; false on a non-number.
bool number(const std::string& file, const YAML::Node& n, const char* key, double fallback,
            double& out, std::string& err) {
  const YAML::Node v = n[key];
  if (!v) {
    out = fallback;
    return true;
  }
  try {
    out = v.as<double>();
  } catch (const YAML::Exception&) {
    err = at(file, v) + ": " + key + ": expected a number";
    return false;
  }
  if (!std::isfinite(out) || out < 0.0) {
    err = at(file, v) + ": " + key + ": expected a finite number >= 0";
    return false;
  }
  return true;
}

bool read_chain(const std::string& file, std::vector<calib::ChainLink>& chain,
                Eigen::Vector3d& point, std::string& err) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    err = file + ": cannot open";
    return false;
  } catch (const YAML::Exception& e) {
    err = file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
          ": " + e.msg;
    return false;
  }
  const YAML::Node links = root["links"];
  if (!links || !links.IsSequence() || links.size() == 0) {
    err = file +
          ": expected `links:`, a list of {name, matrix, rotation_rms_deg, "
          "translation_rms_mm}";
    return false;
  }
  if (const YAML::Node p = root["point_mm"]) {
    if (!p.IsSequence() || p.size() != 3) {
      err = at(file, p) + ": point_mm: expected [x, y, z]";
      return false;
    }
    for (std::size_t i = 0; i < 3; ++i) point[static_cast<Eigen::Index>(i)] = p[i].as<double>(0.0);
  }
  for (const YAML::Node& l : links) {
    if (!l.IsMap()) {
      err = at(file, l) + ": a link is a mapping {name, matrix, rotation_rms_deg, ...}";
      return false;
    }
    const std::string name = l["name"] ? l["name"].as<std::string>("") : "";
    if (name.empty()) {
      err = at(file, l) + ": the link has no name";
      return false;
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    if (const YAML::Node m = l["matrix"]) {
      if (!m.IsSequence() || (m.size() != 16 && m.size() != 12)) {
        err = at(file, m) + ": matrix: expected 12 or 16 numbers (row by row), got " +
              std::to_string(m.IsSequence() ? m.size() : 0);
        return false;
      }
      Eigen::Matrix3d r;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
          r(i, j) =
              m[4 * static_cast<std::size_t>(i) + static_cast<std::size_t>(j)].as<double>(0.0);
        t.translation()[i] = m[4 * static_cast<std::size_t>(i) + 3U].as<double>(0.0);
      }
      if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0) {
        err = at(file, m) + ": matrix: the rotation part is not a rotation";
        return false;
      }
      t.linear() = r;
    }
    if (l["inverse"] && l["inverse"].as<bool>(false)) t = t.inverse();
    double rot_deg = 0.0;
    double trans_mm = 0.0;
    if (!number(file, l, "rotation_rms_deg", 0.0, rot_deg, err) ||
        !number(file, l, "translation_rms_mm", 0.0, trans_mm, err)) {
      return false;
    }
    chain.push_back(calib::isotropic_link(name, t, rot_deg, trans_mm));
  }
  return true;
}

}  // namespace

int run_calib_us_pointer(const CalibOptions& opt) {
  const std::string cmd = "us-pointer";
  std::vector<calib_io::CsvRow> rows;
  std::string err;
  if (!calib_io::read_csv(opt.data, {17}, rows, err)) return calib_fail(cmd, err);
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> tips;
  std::vector<Eigen::Isometry3d> ref_marker;
  for (const calib_io::CsvRow& row : rows) {
    pixels.emplace_back(row.values[0], row.values[1]);
    tips.emplace_back(row.values[2], row.values[3], row.values[4]);
    ref_marker.push_back(pose_from_row(row.values, 5));
  }
  calib::UsPointerOptions uo;
  uo.c_medium_m_s = opt.c_medium_m_s;
  uo.c_scanner_m_s = opt.c_scanner_m_s;
  uo.outlier_threshold_mm = opt.outlier_mm;
  if (opt.scale_mm_px.size() == 2) {
    uo.fix_scale = true;
    uo.sx_mm_px = opt.scale_mm_px[0];
    uo.sy_mm_px = opt.scale_mm_px[1];
  }
  const calib::UsPointerResult r = calib::calibrate_us_pointer(tips, ref_marker, pixels, uo);
  if (!r.ok) return calib_fail(cmd, opt.data + ": " + r.error);
  CalibOutput out(cmd);
  out.transform(name_or(opt.from, "Image"), name_or(opt.to, "Probe"), r.marker_image, r.rms_mm);
  out.scaled_transform(name_or(opt.from, "Image"), name_or(opt.to, "Probe"), r.marker_image,
                       Eigen::Vector3d(r.sx_mm_px, r.sy_mm_px * r.axial_factor, 1.0), r.rms_mm);
  out.value("observations", static_cast<double>(pixels.size()));
  out.value("used", static_cast<double>(r.points));
  out.value("sx_mm_px", r.sx_mm_px, "mm/px");
  out.value("sy_mm_px", r.sy_mm_px, "mm/px");
  out.value("axial_factor", r.axial_factor);
  out.value("rotation_sd_deg", r.rotation_sd_deg, "deg");
  out.value("translation_sd_mm", r.translation_sd_mm, "mm");
  out.stats("reprojection", r.residuals_mm);
  if (!opt.evaluate.empty()) {
    std::vector<calib_io::CsvRow> eval_rows;
    if (!calib_io::read_csv(opt.evaluate, {14}, eval_rows, err)) return calib_fail(cmd, err);
    std::vector<Eigen::Isometry3d> poses;
    std::vector<Eigen::Vector3d> px;
    for (const calib_io::CsvRow& row : eval_rows) {
      px.emplace_back(row.values[0], row.values[1], 0.0);
      poses.push_back(pose_from_row(row.values, 2));
    }
    std::optional<Eigen::Vector3d> truth;
    if (opt.truth.size() == 3) truth = Eigen::Vector3d(opt.truth[0], opt.truth[1], opt.truth[2]);
    const calib::UsPointerAccuracy a = calib::evaluate_us_calibration(r, poses, px, truth);
    if (!a.ok) return calib_fail(cmd, opt.evaluate + ": " + a.error);
    out.value("evaluation_points", static_cast<double>(px.size()));
    out.vector("evaluation_centroid_mm", a.centroid_ref_mm, "mm");
    out.vector("precision_sd_mm", a.sd_axes_mm, "mm");
    out.value("precision_mean_mm", a.precision_mean_mm, "mm");
    out.value("precision_rms_mm", a.precision_rms_mm, "mm");
    if (a.has_truth) {
      out.vector("accuracy_mean_error_mm", a.mean_error_mm, "mm");
      out.value("accuracy_mm", a.accuracy_mm, "mm");
      out.value("accuracy_rms_mm", a.accuracy_rms_mm, "mm");
    }
  }
  return out.finish(opt);
}

int run_calib_chain_error(const CalibOptions& opt) {
  const std::string cmd = "chain-error";
  std::vector<calib::ChainLink> chain;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::string err;
  if (!read_chain(opt.chain, chain, point, err)) return calib_fail(cmd, err);
  if (opt.target.size() == 3) point = Eigen::Vector3d(opt.target[0], opt.target[1], opt.target[2]);
  const calib::BudgetResult lin = calib::propagate(chain, point);
  if (!lin.ok) return calib_fail(cmd, lin.error);
  const calib::BudgetResult mc = calib::monte_carlo(chain, point, opt.samples, opt.seed);
  if (!mc.ok) return calib_fail(cmd, mc.error);
  CalibOutput out(cmd);
  out.vector("point_in_mm", point, "mm");
  out.vector("point_out_mm", lin.point_out, "mm");
  out.value("rms_first_order_mm", lin.rms_mm, "mm");
  out.value("rms_monte_carlo_mm", mc.rms_mm, "mm");
  out.value("naive_sum_of_rms_mm", lin.naive_sum_rms_mm, "mm");
  out.value("monte_carlo_samples", static_cast<double>(opt.samples));
  for (std::size_t i = 0; i < chain.size(); ++i) {
    out.value("share_" + chain[i].name + "_mm", lin.contribution_rms_mm[i], "mm");
  }
  return out.finish(opt);
}

}  // namespace sonoservo::host
