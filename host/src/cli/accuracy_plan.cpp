#include "cli/accuracy_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim_us/rng.hpp"
#include "tracking/marker_pose.hpp"

namespace sonoservo::host {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kMaxDraws = 500;  // pose draws per segment before giving up

bool inside(const tracking::ImageBox& box, const Eigen::Vector3d& p, double margin_mm) {
  for (int a = 0; a < 3; ++a) {
    if (!(p(a) >= box.min_mm(a) + margin_mm && p(a) <= box.max_mm(a) - margin_mm)) return false;
  }
  return true;
}

std::string location_name(double a, double b, double depth) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.0f,%.0f,%.0f)", a, b, depth);
  return buf;
}

}  // namespace

std::vector<TrackLocation> accuracy_locations(const sim_us::ImagingParams& params) {
  const int d = params.depth_axis;
  const int l1 = (d + 1) % 3;
  const int l2 = (d + 2) % 3;
  auto place = [&](double a, double b, double depth) {
    Eigen::Vector3d p;
    p(l1) = a;
    p(l2) = b;
    p(d) = depth;
    return p;
  };
  std::vector<TrackLocation> out;
  const double paper[6][3] = {{28, 50, 100}, {48, 30, 100}, {48, 50, 100},
                              {48, 70, 100}, {48, 50, 50},  {48, 50, 85}};
  for (const auto& p : paper) {
    out.push_back({location_name(p[0], p[1], p[2]), place(p[0], p[1], p[2]), true});
  }
  const tracking::ImageBox box = params.box();
  const double fractions[3] = {0.2, 0.5, 0.8};
  const double depths[3] = {45.0, 85.0, 125.0};
  for (double depth : depths) {
    for (double f1 : fractions) {
      for (double f2 : fractions) {
        const double a = std::round(box.min_mm(l1) + f1 * (box.max_mm(l1) - box.min_mm(l1)));
        const double b = std::round(box.min_mm(l2) + f2 * (box.max_mm(l2) - box.min_mm(l2)));
        out.push_back({location_name(a, b, depth), place(a, b, depth), false});
      }
    }
  }
  return out;
}

bool pose_fits(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis,
               const tracking::ImageBox& box, const sim_us::InstrumentModel& instrument,
               double margin_mm) {
  const sim_us::PoseResult pr = sim_us::pose_from_tip(tip_mm, axis, 0.0, box, instrument);
  if (pr.frame_status != tracking::FrameStatus::kOk) return false;
  if (!inside(box, tip_mm, margin_mm)) return false;
  const double r = instrument.sleeve_radius_mm + instrument.ridge_height_mm;
  const Eigen::Vector3d u = axis.normalized();
  const Eigen::Vector3d origin = tip_mm - instrument.tip_offset_mm * u;  // z_M = 0
  return inside(box, origin, margin_mm + r) &&
         inside(box, origin + instrument.marker.length_mm * u, margin_mm + r);
}

Plan plan_segments(const PlanOptions& opt, const sim_us::ImagingParams& params,
                   const sim_us::InstrumentModel& instrument) {
  Plan plan;
  plan.locations = accuracy_locations(params);
  if (opt.frames_per_segment == 0 || opt.trials == 0) {
    plan.problem = "no volumes to plan";
    return plan;
  }
  const tracking::ImageBox box = params.box();
  const int d = params.depth_axis;
  // θ starts: golden-ratio steps around the circle from a seeded offset.
  sim_us::Rng run_rng(opt.seed, 0);
  const double theta_offset = run_rng.uniform();
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  const double theta_step = opt.theta_rate_deg_s * kDeg / opt.frame_rate_hz;

  const std::size_t count = (opt.trials + opt.frames_per_segment - 1) / opt.frames_per_segment;
  plan.segments.reserve(count);
  for (std::size_t s = 0; s < count; ++s) {
    SegmentPlan seg;
    seg.index = s;
    seg.location = s % plan.locations.size();
    seg.first_volume = s * opt.frames_per_segment;
    seg.frames = std::min(opt.frames_per_segment, opt.trials - seg.first_volume);
    const double u = theta_offset + golden * static_cast<double>(s);
    seg.theta0_rad = 2.0 * std::numbers::pi * (u - std::floor(u));
    seg.theta_step_rad = (s % 2 == 0) ? theta_step : -theta_step;
    seg.tip_mm = plan.locations[seg.location].tip_mm;

    sim_us::Rng rng(opt.seed, 1 + s);  // each segment its own stream
    bool found = false;
    for (int draw = 0; draw < kMaxDraws && !found; ++draw) {
      seg.pitch_rad = rng.uniform(opt.pitch_min_deg, opt.pitch_max_deg) * kDeg;
      seg.yaw_rad = rng.uniform(0.0, 2.0 * std::numbers::pi);
      // Drift: a random direction, at most max_step_mm per volume.
      Eigen::Vector3d dir(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      if (dir.norm() < 1e-6) dir = Eigen::Vector3d::UnitX();
      seg.step_mm = dir.normalized() * rng.uniform(0.0, opt.max_step_mm);
      const Eigen::Vector3d axis = sim_us::axis_from_angles(seg.pitch_rad, seg.yaw_rad, d);
      const Eigen::Vector3d last = seg.tip_mm + static_cast<double>(seg.frames - 1) * seg.step_mm;
      found = pose_fits(seg.tip_mm, axis, box, instrument, opt.margin_mm) &&
              pose_fits(last, axis, box, instrument, opt.margin_mm);
    }
    if (!found) {
      plan.problem = "location " + plan.locations[seg.location].name +
                     ": no pose keeps the tip and marker inside the image";
      return plan;
    }
    plan.segments.push_back(seg);
  }
  return plan;
}

FramePose frame_pose(const SegmentPlan& s, std::size_t k, int depth_axis) {
  const double kk = static_cast<double>(k);
  FramePose p;
  p.tip_mm = s.tip_mm + kk * s.step_mm;
  p.axis = sim_us::axis_from_angles(s.pitch_rad, s.yaw_rad, depth_axis);
  p.theta_rad = tracking::wrap_two_pi(s.theta0_rad + kk * s.theta_step_rad);
  return p;
}

}  // namespace sonoservo::host
