// Accuracy of the calibration toolkit on synthetic data with the seeds' noise (issue 6 targets):
// seeded trials per algorithm, one table. Usage:
//   calib_accuracy [--trials N] [--seed S] [--require-targets]
// Noise: tracker positions 0.23 mm RMS (3D, isotropic: 0.23/sqrt(3) per axis), tracker
// rotations 0.15 deg RMS (3D), ultrasound pixels 0.5 px per axis. Targets (exit 3 with
// --require-targets when one fails): registration FRE and TRE, and the pivot tip error, within
// 10 % of theory; hand-eye "refined" no worse than the best closed-form method (OpenCV's
// methods: docs/calibration.md); pointer ultrasound calibration <= 1 mm RMS with 60 points.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "calib/error_budget.hpp"
#include "calib/hand_eye.hpp"
#include "calib/pivot.hpp"
#include "calib/port.hpp"
#include "calib/registration.hpp"
#include "calib/rigid.hpp"
#include "calib/us_pointer.hpp"

namespace {

using sonoservo::host::calib::Iso3;
namespace calib = sonoservo::host::calib;

constexpr double kFleMm = 0.23;   // 3D RMS tracker position noise
constexpr double kRotDeg = 0.15;  // 3D RMS tracker rotation noise
constexpr double kPixelSd = 0.5;  // per-axis pixel noise
constexpr double kDeg = M_PI / 180.0;

struct Noise {
  std::mt19937_64 rng;
  std::normal_distribution<double> unit{0.0, 1.0};
  std::uniform_real_distribution<double> uni{-1.0, 1.0};
  explicit Noise(std::uint64_t seed) : rng(seed) {}
  Eigen::Vector3d gauss3(double rms_3d) {
    const double s = rms_3d / std::sqrt(3.0);
    return {s * unit(rng), s * unit(rng), s * unit(rng)};
  }
  Eigen::Vector3d uniform3(double half) {
    return {half * uni(rng), half * uni(rng), half * uni(rng)};
  }
  Iso3 pose(double max_angle_rad, double max_mm) {
    const Eigen::Vector3d axis = uniform3(1.0).normalized();
    return calib::make_iso(calib::exp_so3(axis * max_angle_rad * std::abs(uni(rng))),
                           uniform3(max_mm));
  }
  Iso3 perturb(const Iso3& t) {
    return calib::make_iso(calib::exp_so3(gauss3(kRotDeg * kDeg)) * t.linear(),
                           t.translation() + gauss3(kFleMm));
  }
};

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

int failures = 0;
void check(bool ok, const char* what) {
  if (!ok) {
    ++failures;
    std::printf("  TARGET MISSED: %s\n", what);
  }
}

void registration(int trials, std::uint64_t seed) {
  Noise nz(seed);
  constexpr int kN = 8;
  std::vector<Eigen::Vector3d> fid;
  fid.reserve(kN);
  for (int i = 0; i < kN; ++i) fid.push_back(nz.uniform3(50.0));
  const Eigen::Vector3d target(10.0, -5.0, 90.0);
  std::vector<double> fre;
  std::vector<double> tre;
  for (int t = 0; t < trials; ++t) {
    const Iso3 truth = nz.pose(M_PI, 200.0);
    std::vector<Eigen::Vector3d> moving;
    std::vector<Eigen::Vector3d> fixed;
    for (const auto& p : fid) {
      moving.push_back(p + nz.gauss3(kFleMm));
      fixed.push_back(truth * p + nz.gauss3(kFleMm));
    }
    const calib::RegistrationResult r = calib::register_points(moving, fixed);
    if (!r.ok) continue;
    fre.push_back(r.fre_rms_mm);
    tre.push_back((r.fixed_moving * target - truth * target).norm());
  }
  // Noise on both point sets: the effective FLE is sqrt(2) times one set's.
  const double fle = kFleMm * std::sqrt(2.0);
  const double fre_theory = calib::expected_fre_rms(kN, fle);
  const double tre_theory = calib::predicted_tre_rms(fid, fle, target);
  std::printf("registration, %d fiducials, FLE %.3f mm per set, %zu trials\n", kN, kFleMm,
              fre.size());
  std::printf("  %-22s %10s %10s %8s\n", "", "measured", "theory", "ratio");
  std::printf("  %-22s %10.4f %10.4f %8.3f\n", "FRE RMS [mm]", rms(fre), fre_theory,
              rms(fre) / fre_theory);
  std::printf("  %-22s %10.4f %10.4f %8.3f\n", "TRE RMS at target [mm]", rms(tre), tre_theory,
              rms(tre) / tre_theory);
  check(std::abs(rms(fre) / fre_theory - 1.0) <= 0.10, "registration FRE within 10 % of theory");
  check(std::abs(rms(tre) / tre_theory - 1.0) <= 0.10, "registration TRE within 10 % of theory");
}

void pivot(int trials, std::uint64_t seed) {
  Noise nz(seed);
  const Eigen::Vector3d tip(1.5, -0.5, 160.0);
  const Eigen::Vector3d pivot_pt(50.0, 20.0, -1500.0);
  constexpr int kPoses = 60;
  std::vector<double> err;
  double theory_sq = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::vector<Iso3> poses;
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < kPoses; ++i) {
      Iso3 p = nz.pose(35.0 * kDeg, 0.0);
      p.translation() = pivot_pt - p.linear() * tip + nz.gauss3(kFleMm);
      poses.push_back(p);
      Eigen::Matrix<double, 3, 6> a;
      a << p.linear(), -Eigen::Matrix3d::Identity();
      ata += a.transpose() * a;
    }
    // Theory: tip block of sigma^2 (A^T A)^-1, sigma the per-axis position noise.
    const double s2 = kFleMm * kFleMm / 3.0;
    theory_sq += (s2 * ata.inverse()).topLeftCorner<3, 3>().trace();
    const calib::PivotResult r = calib::calibrate_pivot(poses);
    if (r.ok) err.push_back((r.tip_stylus_mm - tip).norm());
  }
  const double theory = std::sqrt(theory_sq / trials);
  std::printf("pivot, %d poses within 35 deg, %zu trials\n", kPoses, err.size());
  std::printf("  %-22s %10.4f %10.4f %8.3f\n", "tip error RMS [mm]", rms(err), theory,
              rms(err) / theory);
  check(std::abs(rms(err) / theory - 1.0) <= 0.10, "pivot tip error within 10 % of theory");
}

void hand_eye(int trials, std::uint64_t seed) {
  Noise nz(seed);
  constexpr int kPoses = 20;
  const calib::HandEyeMethod methods[] = {
      calib::HandEyeMethod::kTsaiLenz, calib::HandEyeMethod::kParkMartin,
      calib::HandEyeMethod::kDaniilidis, calib::HandEyeMethod::kRefined};
  std::vector<double> rot[4];
  std::vector<double> tr[4];
  for (int t = 0; t < trials; ++t) {
    const Iso3 x = nz.pose(M_PI, 100.0);
    const Iso3 target = nz.pose(M_PI, 600.0);
    std::vector<Iso3> bg;
    std::vector<Iso3> ct;
    for (int i = 0; i < kPoses; ++i) {
      const Iso3 g = nz.pose(30.0 * kDeg, 200.0);
      bg.push_back(g);
      ct.push_back(nz.perturb(x.inverse() * g.inverse() * target));
    }
    for (int m = 0; m < 4; ++m) {
      const calib::HandEyeResult r = calib::hand_eye(bg, ct, methods[m]);
      if (!r.ok) continue;
      rot[m].push_back(calib::rotation_distance(r.x.linear(), x.linear()) / kDeg);
      tr[m].push_back((r.x.translation() - x.translation()).norm());
    }
  }
  std::printf("hand-eye AX = XB, %d poses within 30 deg, tracker %.2f mm / %.2f deg, %d trials\n",
              kPoses, kFleMm, kRotDeg, trials);
  std::printf("  %-12s %14s %14s %14s %14s\n", "method", "rot mean [deg]", "rot RMS [deg]",
              "trans mean[mm]", "trans RMS [mm]");
  double best_closed_rot = 1e9;
  double best_closed_tr = 1e9;
  for (int m = 0; m < 4; ++m) {
    std::printf("  %-12s %14.4f %14.4f %14.4f %14.4f\n", calib::hand_eye_method_name(methods[m]),
                mean(rot[m]), rms(rot[m]), mean(tr[m]), rms(tr[m]));
    if (m < 3) {
      best_closed_rot = std::min(best_closed_rot, rms(rot[m]));
      best_closed_tr = std::min(best_closed_tr, rms(tr[m]));
    }
  }
  check(rms(rot[3]) <= best_closed_rot * 1.02,
        "hand-eye refined rotation no worse than closed forms");
  check(rms(tr[3]) <= best_closed_tr * 1.02,
        "hand-eye refined translation no worse than closed forms");
}

void us_pointer(int trials, std::uint64_t seed) {
  Noise nz(seed);
  constexpr int kPoints = 60;
  std::vector<double> reproj;
  std::vector<double> rot;
  std::vector<double> tr;
  std::vector<double> scale;
  for (int t = 0; t < trials; ++t) {
    const Iso3 marker_image = nz.pose(0.5, 60.0);
    const double sx = 0.12;
    const double sy = 0.10;
    std::vector<Eigen::Vector3d> tips;
    std::vector<Iso3> ref_marker;
    std::vector<Eigen::Vector2d> pixels;
    for (int i = 0; i < kPoints; ++i) {
      const Iso3 rm = nz.pose(0.5, 200.0);
      const Eigen::Vector2d px(200.0 * nz.uni(nz.rng), 250.0 + 200.0 * nz.uni(nz.rng));
      const Eigen::Vector3d tip =
          rm * (marker_image * Eigen::Vector3d(sx * px.x(), sy * px.y(), 0.0));
      tips.push_back(tip + nz.gauss3(kFleMm));
      ref_marker.push_back(nz.perturb(rm));
      pixels.emplace_back(px.x() + kPixelSd * nz.unit(nz.rng), px.y() + kPixelSd * nz.unit(nz.rng));
    }
    const calib::UsPointerResult r =
        calib::calibrate_us_pointer(tips, ref_marker, pixels, calib::UsPointerOptions{});
    if (!r.ok) continue;
    reproj.push_back(r.rms_mm);
    rot.push_back(calib::rotation_distance(r.marker_image.linear(), marker_image.linear()) / kDeg);
    tr.push_back((r.marker_image.translation() - marker_image.translation()).norm());
    scale.push_back(100.0 *
                    std::max(std::abs(r.sx_mm_px / sx - 1.0), std::abs(r.sy_mm_px / sy - 1.0)));
  }
  std::printf("pointer ultrasound calibration, %d points, %.1f px pixel noise, %zu trials\n",
              kPoints, kPixelSd, reproj.size());
  std::printf("  reprojection RMS [mm]: mean %.3f, max %.3f\n", mean(reproj),
              *std::max_element(reproj.begin(), reproj.end()));
  std::printf(
      "  calibration error: rotation RMS %.3f deg, translation RMS %.3f mm, scale RMS %.3f %%\n",
      rms(rot), rms(tr), rms(scale));
  check(*std::max_element(reproj.begin(), reproj.end()) <= 1.0,
        "pointer ultrasound calibration <= 1 mm RMS with 60 points");
}

void port(int trials, std::uint64_t seed) {
  Noise nz(seed);
  std::vector<double> err;
  double predicted = 0.0;
  for (int t = 0; t < trials; ++t) {
    const Eigen::Vector3d port_pt = nz.uniform3(50.0);
    std::vector<calib::Line3> lines;
    for (int i = 0; i < 20; ++i) {
      calib::Line3 l;
      const Eigen::Vector3d d =
          Eigen::Vector3d(0.5 * nz.uni(nz.rng), 0.5 * nz.uni(nz.rng), 1.0).normalized();
      // A tracked shaft: two points 40 mm apart around the port, each with tracker noise.
      const Eigen::Vector3d a = port_pt - 20.0 * d + nz.gauss3(kFleMm);
      const Eigen::Vector3d b = port_pt + 20.0 * d + nz.gauss3(kFleMm);
      l.point_mm = a;
      l.direction = (b - a).normalized();
      lines.push_back(l);
    }
    const calib::PortResult r = calib::estimate_port(lines);
    if (!r.ok) continue;
    err.push_back((r.port_mm - port_pt).norm());
    predicted += r.covariance_mm2.trace();
  }
  const double pred = std::sqrt(predicted / static_cast<double>(err.size()));
  std::printf("port from 20 tracked shaft lines, %zu trials\n", err.size());
  std::printf("  %-22s %10.4f %10.4f %8.3f\n", "port error RMS [mm]", rms(err), pred,
              rms(err) / pred);
}

void budget(std::uint64_t seed) {
  // The report's T_GOAL chain with its link accuracies (docs/calibration.md).
  std::vector<calib::ChainLink> chain;
  chain.push_back(calib::isotropic_link(
      "base_effector", calib::make_iso(Eigen::Matrix3d::Identity(), {400, 0, 300}), 0.05, 0.5));
  chain.push_back(calib::isotropic_link(
      "effector_tracker", calib::make_iso(calib::exp_so3({0, M_PI / 2, 0}), {0, 80, 100}), 0.5,
      4.0));
  chain.push_back(calib::isotropic_link(
      "tracker_marker", calib::make_iso(Eigen::Matrix3d::Identity(), {0, 0, 600}), 0.15, 0.23));
  chain.push_back(calib::isotropic_link(
      "marker_probe", calib::make_iso(Eigen::Matrix3d::Identity(), {0, 30, 40}), 0.3, 1.0));
  const Eigen::Vector3d point(0, 0, 60);
  const calib::BudgetResult lin = calib::propagate(chain, point);
  const calib::BudgetResult mc = calib::monte_carlo(chain, point, 20000, seed);
  std::printf("chain error budget (4 links, point 60 mm deep)\n");
  std::printf("  first order %.3f mm, Monte Carlo %.3f mm, naive sum of RMS %.3f mm\n", lin.rms_mm,
              mc.rms_mm, lin.naive_sum_rms_mm);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    std::printf("    %-18s share %.3f mm\n", chain[i].name.c_str(), lin.contribution_rms_mm[i]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 200;
  std::uint64_t seed = 1;
  bool require = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--trials") == 0 && i + 1 < argc) {
      trials = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--require-targets") == 0) {
      require = true;
    } else {
      std::fprintf(stderr, "usage: %s [--trials N] [--seed S] [--require-targets]\n", argv[0]);
      return 2;
    }
  }
  std::printf("calib_accuracy: seed %llu, %d trials per algorithm\n",
              static_cast<unsigned long long>(seed), trials);
  registration(trials, seed);
  pivot(trials, seed + 1);
  hand_eye(trials, seed + 2);
  us_pointer(trials, seed + 3);
  port(trials, seed + 4);
  budget(seed + 5);
  std::printf("%s\n", failures == 0 ? "all targets met" : "some targets missed");
  return require && failures > 0 ? 3 : 0;
}
